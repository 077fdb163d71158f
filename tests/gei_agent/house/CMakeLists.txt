gei_test(house_data_test SOURCES HouseDataTest.cpp DEPS gei_house LABELS house)
