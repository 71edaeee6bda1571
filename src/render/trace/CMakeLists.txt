# src/render/trace: adf_trace (adf::trace), cameras, scenes, frame set-up, images/PNG and the CPU
# tracer of packed ADFs (Bastos & Celes 2008, section 4); no GL. Headers: <adf/trace/...>.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(nlohmann_json 3 CONFIG REQUIRED)

add_library(adf_trace
    src/camera.cpp
    src/cpu_tracer.cpp
    src/empty_space.cpp
    src/image.cpp
    src/render_settings.cpp
    src/scene.cpp
    src/trace_setup.cpp)
add_library(adf::trace ALIAS adf_trace)
target_include_directories(adf_trace PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
# nlohmann-json is header-only: a build-time dependency, not one of the installed package. Debian's
# stb is a library (-lstb): adfConfig.cmake finds it for adf::trace.
target_link_libraries(adf_trace PUBLIC adf::core PRIVATE PkgConfig::STB
    $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
    $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)
set_target_properties(adf_trace PROPERTIES EXPORT_NAME trace)
install(TARGETS adf_trace EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)

