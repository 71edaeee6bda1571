# adf::openvdb: VDB level sets in (validation, band extension), meshes in (OFF/OBJ/STL/PLY through
# OpenVDB's meshToLevelSet) and ADFs out (narrow-band level sets). The only part of the project
# that includes OpenVDB headers; its OpenVDB-free API (level_set.h, mesh.h, check.h) is what the
# CLI and Python use.
if(NOT ADF_PLUGIN_OPENVDB)
    return()
endif()

include(${PROJECT_SOURCE_DIR}/cmake/AdfFindOpenVDB.cmake)
adf_find_openvdb(REQUIRED)

add_library(adf_openvdb STATIC
    src/check.cpp
    src/convert.cpp
    src/export.cpp
    src/band_extension.cpp
    src/import.cpp
    src/mesh_to_volume.cpp
    src/mesh_io.cpp
    src/provenance.cpp
    src/source_field.cpp
    src/validate.cpp
    src/vdb_preflight.cpp)
add_library(adf::openvdb ALIAS adf_openvdb)
target_include_directories(adf_openvdb PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_link_libraries(adf_openvdb PUBLIC adf::core OpenVDB::openvdb
    PRIVATE $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)

set_target_properties(adf_openvdb PROPERTIES EXPORT_NAME openvdb)
install(TARGETS adf_openvdb EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
