gei_add_subdirectories()

# The include-direction rule of cmake/CheckIncludeDirection.cmake, checked again on every
# test run (the configure-time check sees the tree only when CMake re-runs).
add_test(NAME include_direction
         COMMAND ${CMAKE_COMMAND} -DGEI_SOURCE_ROOT=${GEI_SOURCE_ROOT} -P ${GEI_SOURCE_ROOT}/cmake/CheckIncludeDirection.cmake)
set_tests_properties(include_direction PROPERTIES LABELS unit)
