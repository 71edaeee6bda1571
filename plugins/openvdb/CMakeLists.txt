# adf::openvdb: VDB level sets in (validation, band extension), meshes in (OFF/OBJ/STL/PLY through
# OpenVDB's meshToLevelSet) and ADFs out (narrow-band level sets). The only part of the project
# that includes OpenVDB headers; its OpenVDB-free API (level_set.h, mesh.h, check.h) is what the
# CLI and Python use.
if(NOT ADF_PLUGIN_OPENVDB)
    return()
endif()

# PLATFORM.md: TBB and OpenEXR by CONFIG first, then OpenVDB's find module (its folder also holds
# older FindTBB / FindOpenEXR modules that must not win).
find_package(TBB CONFIG REQUIRED)
find_package(OpenEXR CONFIG QUIET)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB 10 REQUIRED)

add_library(adf_openvdb STATIC
    src/check.cpp
    src/convert.cpp
    src/export.cpp
    src/band_extension.cpp
    src/import.cpp
    src/mesh_to_volume.cpp
    src/mesh_io.cpp
    src/source_field.cpp
    src/validate.cpp
    src/vdb_preflight.cpp)
add_library(adf::openvdb ALIAS adf_openvdb)
target_include_directories(adf_openvdb PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_link_libraries(adf_openvdb PUBLIC adf::core OpenVDB::openvdb
    PRIVATE $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)

install(TARGETS adf_openvdb EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
