gei_test(feeder_tests SOURCES DssParserTest.cpp DssWriterTest.cpp BusBlocksTest.cpp DEPS gei_feeder LABELS feeder)
