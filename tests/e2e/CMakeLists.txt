# The paper's narrative on a recorded full run (skipped unless GEI_E2E_RUN names one).
add_test(NAME e2e_paper_narrative
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_paper_narrative.py
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(e2e_paper_narrative PROPERTIES LABELS e2e SKIP_RETURN_CODE 77)
