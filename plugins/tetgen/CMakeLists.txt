# adf::tetgen: tetrahedral meshes of an ADF's interior, by isosurface stuffing or through TetGen
# (Debian's libtet1.5-dev): iso-surface, isotropic remeshing onto it, TetGen in a child process,
# quality, mesh files. The
# only part of the project that includes tetgen.h (in src/tetgen_child.cpp); its API (tetmesh.h)
# is free of TetGen types.
if(NOT ADF_PLUGIN_TETGEN)
    return()
endif()
# TetGen has no CMake or pkg-config file (PLATFORM.md).
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)

add_library(adf_tetgen STATIC
    src/boundary_slivers.cpp
    src/iso_surface.cpp
    src/quality.cpp
    src/remesh.cpp
    src/stuffing.cpp
    src/tet_io.cpp
    src/tetgen_child.cpp
    src/tetmesh.cpp)
add_library(adf::tetgen ALIAS adf_tetgen)
target_include_directories(adf_tetgen PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_include_directories(adf_tetgen PRIVATE ${TETGEN_INCLUDE_DIR})
# The library's path goes into the exported target as is: Debian's libtet.so.
target_link_libraries(adf_tetgen PUBLIC adf::core PRIVATE ${TETGEN_LIBRARY}
    $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)

set_target_properties(adf_tetgen PROPERTIES EXPORT_NAME tetgen)
install(TARGETS adf_tetgen EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
