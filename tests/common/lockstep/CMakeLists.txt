gei_test(test_lockstep SOURCES StepBarrierTest.cpp DEPS gei_lockstep LABELS unit)
