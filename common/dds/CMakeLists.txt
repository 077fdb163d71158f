gei_library(gei_dds SOURCES Participant.cpp HouseIdFilter.cpp DEPS gei_idl fastrtps fastcdr)
