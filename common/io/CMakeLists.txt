gei_library(gei_io SOURCES CsvWriter.cpp)
