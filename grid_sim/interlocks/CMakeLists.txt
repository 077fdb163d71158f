gei_library(gei_interlocks SOURCES InterlockDecision.cpp SwitchInterlock.cpp SourceInterlock.cpp
            DEPS gei_core)
