# adf::openvdb: VDB level sets in (validation, band extension), meshes in (OFF/OBJ/STL/PLY through
# OpenVDB's meshToLevelSet), ADFs out (narrow-band level sets, .vdb or NanoVDB .nvdb) and .nvdb
# level sets in. The only part of the project that includes OpenVDB and NanoVDB headers; its
# OpenVDB-free API (level_set.h, mesh.h, check.h) is what the CLI and Python use.
if(NOT ADF_PLUGIN_OPENVDB)
    return()
endif()

include(${PROJECT_SOURCE_DIR}/cmake/AdfFindOpenVDB.cmake)
adf_find_openvdb(REQUIRED)
# NanoVDB (header-only, Debian's libnanovdb-dev) for .nvdb files in and out.
find_path(ADF_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h DOC "Folder holding nanovdb/NanoVDB.h")
if(NOT ADF_NANOVDB_INCLUDE_DIR)
    message(FATAL_ERROR "adf: NanoVDB's headers (nanovdb/NanoVDB.h) not found; install "
        "libnanovdb-dev, set ADF_NANOVDB_INCLUDE_DIR, or ADF_PLUGIN_OPENVDB=OFF")
endif()

add_library(adf_openvdb STATIC
    src/check.cpp
    src/convert.cpp
    src/export.cpp
    src/band_extension.cpp
    src/import.cpp
    src/mesh_to_volume.cpp
    src/nanovdb_export.cpp
    src/nanovdb_file.cpp
    src/provenance.cpp
    src/source_field.cpp
    src/validate.cpp
    src/vdb_file.cpp
    src/vdb_preflight.cpp
    src/winding_sign.cpp)
add_library(adf::openvdb ALIAS adf_openvdb)
target_include_directories(adf_openvdb PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_include_directories(adf_openvdb SYSTEM PRIVATE ${ADF_NANOVDB_INCLUDE_DIR})
target_link_libraries(adf_openvdb PUBLIC adf::core OpenVDB::openvdb
    PRIVATE $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)

# Under ADF_SANITIZE, the four OpenVDB-heavy algorithm files (band extension, the source field's
# sampler, mesh to level set, export) take minutes each to compile instrumented on 2 cores; with
# ADF_SANITIZE_OPENVDB_ALGORITHMS=OFF (scripts/test.sh, for CI's time) they are compiled plain, and
# everything else of the plugin (the readers of untrusted bytes included) stays instrumented.
option(ADF_SANITIZE_OPENVDB_ALGORITHMS
    "With ADF_SANITIZE, instrument the OpenVDB plugin's heavy algorithm files too" ON)
if(ADF_SANITIZE AND NOT ADF_SANITIZE_OPENVDB_ALGORITHMS)
    set_source_files_properties(src/band_extension.cpp src/source_field.cpp
        src/mesh_to_volume.cpp src/export.cpp src/winding_sign.cpp
        PROPERTIES COMPILE_OPTIONS "-fno-sanitize=address,undefined")
endif()

set_target_properties(adf_openvdb PROPERTIES EXPORT_NAME openvdb)
install(TARGETS adf_openvdb EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
