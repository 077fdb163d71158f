# The AC comparison needs the power flow (test-only dependency; gei_lindist itself depends on gei_feeder only).
gei_test(lindist_tests SOURCES LinDistTest.cpp DEPS gei_lindist gei_powerflow LABELS lindist)
