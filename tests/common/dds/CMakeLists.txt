gei_test(test_dds SOURCES KeyedReadingTest.cpp ParticipantTest.cpp HouseIdFilterTest.cpp DEPS gei_dds LABELS dds)
