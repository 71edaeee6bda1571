find_package(CLI11 CONFIG QUIET)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_executable(adf
    main.cpp
    cli.cpp
    commands.cpp
    cmd_build.cpp
    cmd_info.cpp)
target_include_directories(adf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
target_link_libraries(adf PRIVATE adf::core adf_warnings adf_sanitize)
install(TARGETS adf RUNTIME DESTINATION bin)
