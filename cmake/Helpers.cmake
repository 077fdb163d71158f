# Small helpers so that each component directory stays a few lines long.

# Warnings for the project's own code.
add_library(gei_warnings INTERFACE)
target_compile_options(gei_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion-null
                       # GCC 12 false positive inside std::string copies (GCC PR 105329).
                       -Wno-restrict)

# gei_library(NAME SOURCES a.cpp b.cpp DEPS lib1 lib2)
# A static library whose headers are included as "<dir>/<Header>.h" from the
# repository root.
function(gei_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${GEI_SOURCE_ROOT})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE gei_warnings)
endfunction()

# gei_executable(NAME SOURCES main.cpp DEPS ...)
function(gei_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${GEI_SOURCE_ROOT})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} gei_warnings)
endfunction()

# gei_test(NAME SOURCES t.cpp DEPS ... [LABELS l]) : one GoogleTest binary, tests
# registered individually with ctest. Tests run from the repository root so that
# data/ paths resolve as they do for users.
function(gei_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${GEI_SOURCE_ROOT})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main gei_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${GEI_SOURCE_ROOT}
                       PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# Add every immediate subdirectory that has a CMakeLists.txt, so that a new
# library needs no edit of its parent.
macro(gei_add_subdirectories)
  file(GLOB _gei_children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _gei_children)
  foreach(_child ${_gei_children})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_child}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_child}/CMakeLists.txt)
      add_subdirectory(${_child})
    endif()
  endforeach()
endmacro()
