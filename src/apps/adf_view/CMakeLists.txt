# adf-view: the interactive GLFW + Dear ImGui viewer over the OpenGL ray caster.
if(NOT TARGET adf_render)
    return()
endif()
find_package(glfw3 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui) # Debian: static lib with the GLFW and
                                                        # OpenGL3 backends built in
find_package(CLI11 CONFIG QUIET)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_executable(adf-view main.cpp orbit_camera.cpp)
target_include_directories(adf-view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
target_link_libraries(adf-view PRIVATE adf::render glfw PkgConfig::IMGUI ${CMAKE_DL_LIBS}
    adf_warnings adf_sanitize)
install(TARGETS adf-view RUNTIME DESTINATION bin)
