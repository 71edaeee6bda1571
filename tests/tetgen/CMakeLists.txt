if(NOT TARGET adf::openvdb)
    return() # the real meshes come through the OpenVDB plugin's converter
endif()
include(${PROJECT_SOURCE_DIR}/tests/openvdb/test_data.cmake)

adf_add_test(test_tetgen LABEL cpu SOURCES test_tetmesh.cpp test_stuffing.cpp
    LIBS adf::tetgen adf::openvdb)
target_compile_definitions(test_tetgen PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")
