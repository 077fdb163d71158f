gei_test(test_dds SOURCES KeyedReadingTest.cpp ParticipantTest.cpp DEPS gei_dds LABELS dds)
