gei_library(gei_dds SOURCES Participant.cpp HouseParticipants.cpp DEPS gei_idl fastrtps fastcdr)
