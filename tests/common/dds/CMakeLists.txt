gei_test(test_dds SOURCES HouseParticipantsTest.cpp KeyedReadingTest.cpp LossRepairTest.cpp ParticipantTest.cpp QueuedDeliveryTest.cpp WriterGateTest.cpp DispatchLogTest.cpp DEPS gei_dds LABELS dds)
