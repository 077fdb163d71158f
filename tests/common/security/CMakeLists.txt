gei_test(test_security SOURCES SecurityTest.cpp DEPS gei_dds LABELS dds)
target_compile_definitions(test_security PRIVATE GEI_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
