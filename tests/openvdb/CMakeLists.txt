if(NOT TARGET adf::openvdb)
    return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/test_data.cmake)

# Import, extension, round trips and queries against OpenVDB.
adf_add_test(test_openvdb LABEL cpu
    SOURCES test_import.cpp test_roundtrip.cpp test_determinism.cpp
    LIBS adf::openvdb)
target_compile_definitions(test_openvdb PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")

# The sign of mesh conversions: winding numbers for open meshes, holes and soups; unsigned.
adf_add_test(test_openvdb_mesh_sign LABEL cpu SOURCES test_mesh_sign.cpp LIBS adf::openvdb)
target_compile_definitions(test_openvdb_mesh_sign PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")

# NanoVDB files out (every codec, read back by NanoVDB) and in (round trips, hostile files).
adf_add_test(test_openvdb_nanovdb LABEL cpu SOURCES test_nanovdb.cpp LIBS adf::openvdb)
target_compile_definitions(test_openvdb_nanovdb PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")

# The ray caster on real level sets: hits against LevelSetRayIntersector, false misses.
if(TARGET adf::trace)
    adf_add_test(test_openvdb_trace LABEL cpu SOURCES test_trace_vdb.cpp
        LIBS adf::openvdb adf::trace adf_reference_trace)
    target_compile_definitions(test_openvdb_trace PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")
endif()

# adf mesh's contouring on a real CAD mesh's ADF (fandisk): manifold, volume, sharp edges.
adf_add_test(test_openvdb_contour LABEL cpu SOURCES test_contour_mesh.cpp LIBS adf::openvdb)
target_compile_definitions(test_openvdb_contour PRIVATE ADF_TEST_MESH_DIR="${ADF_TEST_MESH_DIR}")
