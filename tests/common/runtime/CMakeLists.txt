gei_test(test_runtime_spawner SOURCES SpawnerTest.cpp DEPS gei_runtime LABELS unit)
