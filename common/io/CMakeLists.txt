gei_library(gei_io SOURCES CsvWriter.cpp Checkpoint.cpp DEPS gei_core)
