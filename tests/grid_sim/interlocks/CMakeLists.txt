gei_test(interlocks_tests SOURCES SwitchInterlockTest.cpp SourceInterlockTest.cpp
         DEPS gei_interlocks LABELS unit)
