find_package(CLI11 CONFIG QUIET)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_executable(adf
    main.cpp
    cli.cpp
    commands.cpp
    frames.cpp
    cmd_build.cpp
    cmd_info.cpp
    cmd_mesh.cpp)
target_include_directories(adf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
target_link_libraries(adf PRIVATE adf::core adf_warnings adf_sanitize)
install(TARGETS adf RUNTIME DESTINATION bin)
if(TARGET adf::openvdb)
    target_sources(adf PRIVATE cmd_convert.cpp cmd_export.cpp cmd_check.cpp)
    target_link_libraries(adf PRIVATE adf::openvdb)
    target_compile_definitions(adf PRIVATE ADF_HAVE_OPENVDB)
endif()
if(TARGET adf::tetgen)
    target_sources(adf PRIVATE cmd_tetmesh.cpp)
    target_link_libraries(adf PRIVATE adf::tetgen)
    target_compile_definitions(adf PRIVATE ADF_HAVE_TETGEN)
endif()
if(TARGET adf_trace) # src/render: `adf render` (CPU tracer always, OpenGL and EXR when built)
    target_sources(adf PRIVATE cmd_render.cpp)
    target_link_libraries(adf PRIVATE adf::trace)
    target_compile_definitions(adf PRIVATE ADF_HAVE_RENDER)
    if(TARGET adf_render)
        target_link_libraries(adf PRIVATE adf::render)
        target_compile_definitions(adf PRIVATE ADF_HAVE_GL)
    endif()
    if(TARGET adf_openexr)
        target_link_libraries(adf PRIVATE adf::openexr)
        target_compile_definitions(adf PRIVATE ADF_HAVE_OPENEXR)
    endif()
endif()
