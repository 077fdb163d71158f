gei_test(test_scenario SOURCES ScenarioLoaderTest.cpp ScenarioKeysTest.cpp DEPS gei_scenario yaml-cpp LABELS unit)
# docs/scenario.md is what scenario_keys prints from the loader's table of keys.
add_test(NAME scenario_reference
         COMMAND bash -c "diff -u docs/scenario.md <('$<TARGET_FILE:scenario_keys>') || { echo 'docs/scenario.md differs from the table of keys: regenerate it with build/bin/scenario_keys > docs/scenario.md'; exit 1; }"
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(scenario_reference PROPERTIES LABELS unit)
