adf_add_test(test_core_build LABEL cpu SOURCES test_build.cpp LIBS adf::core)
adf_add_test(test_core_crack_free LABEL cpu SOURCES test_crack_free.cpp LIBS adf::core)
adf_add_test(test_core_pack LABEL cpu SOURCES test_pack.cpp LIBS adf::core)
adf_add_test(test_core_io LABEL cpu SOURCES test_io.cpp LIBS adf::core)
adf_add_test(test_core_quantize LABEL cpu SOURCES test_quantize.cpp LIBS adf::core)
# The mesh readers and writers, on real files.
include(${PROJECT_SOURCE_DIR}/tests/openvdb/test_data.cmake)
adf_add_test(test_core_mesh LABEL cpu SOURCES test_mesh_io.cpp LIBS adf::core)
target_compile_definitions(test_core_mesh PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")
adf_add_test(test_core_winding LABEL cpu SOURCES test_winding_number.cpp LIBS adf::core)
target_compile_definitions(test_core_winding PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")
adf_add_test(test_core_frames LABEL cpu SOURCES test_frame_sequence.cpp LIBS adf::core)
target_compile_definitions(test_core_io PRIVATE ADF_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# The program that wrote the golden .adf files (tests/data/README.md); built so it keeps compiling.
add_executable(make_golden_adf ${PROJECT_SOURCE_DIR}/tests/data/make_golden_adf.cpp)
target_link_libraries(make_golden_adf PRIVATE adf::core adf_warnings)
target_compile_definitions(make_golden_adf PRIVATE ADF_GOLDEN_EXTENSION ADF_GOLDEN_VOXEL_BITS
    ADF_GOLDEN_NORMAL_SOURCE)
adf_add_test(test_core_contour LABEL cpu SOURCES test_contour.cpp LIBS adf::core)
adf_add_test(test_core_simplify LABEL cpu SOURCES test_simplify.cpp test_triangle_grid.cpp
    LIBS adf::core)
