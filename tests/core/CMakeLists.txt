adf_add_test(test_core_build LABEL cpu SOURCES test_build.cpp LIBS adf::core)
adf_add_test(test_core_pack LABEL cpu SOURCES test_pack.cpp LIBS adf::core)
adf_add_test(test_core_io LABEL cpu SOURCES test_io.cpp LIBS adf::core)
