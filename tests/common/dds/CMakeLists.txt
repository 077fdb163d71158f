gei_test(test_dds SOURCES KeyedReadingTest.cpp DEPS gei_dds LABELS dds)
