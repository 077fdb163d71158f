# Every executable of build/bin and script of launch_scripts/: --help exits 0 with the usage
# on stdout, --no-such-option exits 2 naming it, neither starts work (cli.py).
add_test(NAME cli_options
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli.py ${CMAKE_BINARY_DIR}/bin
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(cli_options PROPERTIES LABELS unit TIMEOUT 600)
