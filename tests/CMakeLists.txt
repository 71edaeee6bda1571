# One executable per stage, labelled cpu / gl / slow.
function(adf_add_test name)
    cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
        adf_warnings adf_sanitize)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABEL}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
# The other stages' tests, when their folder and the target they test are both there.
foreach(pair "openvdb:adf_openvdb" "render:adf_render" "openexr:adf_openexr" "apps:adf")
    string(REPLACE ":" ";" pair "${pair}")
    list(GET pair 0 part)
    list(GET pair 1 target)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND TARGET ${target})
        add_subdirectory(${part})
    endif()
endforeach()
