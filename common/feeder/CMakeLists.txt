gei_library(gei_feeder SOURCES FeederModel.cpp DssParser.cpp DssWriter.cpp TapTable.cpp BusBlocks.cpp
            DEPS gei_core)
# Generates data/ieee123/ from the shared OpenDSS files (see data/ieee123/README.md).
gei_executable(feeder_export SOURCES tools/FeederExport.cpp tools/BlackstartFeeder.cpp DEPS gei_feeder CLI11::CLI11)
