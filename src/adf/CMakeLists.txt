add_library(adf_core
    build/builder.cpp
    build/junctions.cpp
    build/octree.cpp
    build/quantize.cpp
    core/memory.cpp
    field/analytic.cpp
    io/adf_file.cpp
    io/atomic_file.cpp
    io/frame_sequence.cpp
    io/legacy_format.cpp
    mesh/contour.cpp
    mesh/detail/iso_grid.cpp
    mesh/detail/leaf_lattice.cpp
    mesh/mesh_io.cpp
    mesh/simplify.cpp
    mesh/triangle_grid.cpp
    mesh/triangle_mesh.cpp
    mesh/winding_number.cpp
    pack/normals.cpp
    pack/pack.cpp
    pack/adf_info.cpp
    pack/content_digest.cpp
    pack/packed_adf.cpp
    pack/perfect_hash.cpp
    query/continuity.cpp
    query/query.cpp)
add_library(adf::core ALIAS adf_core)
target_compile_features(adf_core PUBLIC cxx_std_17)
target_include_directories(adf_core PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/shaders/include>
    $<INSTALL_INTERFACE:include>)
# nlohmann-json (adf info's JSON) is header-only: a build-time dependency, not one of the package's.
find_package(nlohmann_json 3 CONFIG REQUIRED)
target_link_libraries(adf_core PUBLIC glm::glm TBB::tbb Threads::Threads
    PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
    $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)
if(ADF_SANITIZE OR ADF_BUILD_FUZZERS)
    target_link_libraries(adf_core PUBLIC $<BUILD_INTERFACE:adf_sanitize>)
endif()

set_target_properties(adf_core PROPERTIES EXPORT_NAME core)
install(TARGETS adf_core EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION include/adf
    FILES_MATCHING PATTERN "*.h" PATTERN detail EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/shaders/include/ DESTINATION include)
