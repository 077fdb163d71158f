gei_library(gei_dds SOURCES Participant.cpp DEPS gei_idl fastrtps fastcdr)
