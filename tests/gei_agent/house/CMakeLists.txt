gei_test(house_data_test SOURCES HouseDataTest.cpp DEPS gei_house LABELS house)
gei_test(house_model_test SOURCES HouseModelTest.cpp DEPS gei_house LABELS house)
gei_test(house_gei_test SOURCES GeiHouseTest.cpp DEPS gei_house LABELS house)
gei_test(house_flex_test SOURCES FlexCommandTest.cpp DEPS gei_house LABELS house)
