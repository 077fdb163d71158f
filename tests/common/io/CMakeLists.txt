gei_test(test_io_checkpoint SOURCES CheckpointTest.cpp DEPS gei_io LABELS unit)
