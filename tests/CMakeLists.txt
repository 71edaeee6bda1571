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
foreach(pair "openvdb:adf_openvdb" "render:adf_render" "openexr:adf_openexr" "tetgen:adf_tetgen"
        "apps:adf")
    string(REPLACE ":" ";" pair "${pair}")
    list(GET pair 0 part)
    list(GET pair 1 target)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND TARGET ${target})
        add_subdirectory(${part})
    endif()
endforeach()

# Inputs the fuzzers (tests/fuzz, ADF_BUILD_FUZZERS) once crashed on, decoded by the normal build.
if(TARGET adf::openvdb AND TARGET adf::trace)
    adf_add_test(test_fuzz_regressions LABEL cpu SOURCES fuzz/test_regressions.cpp
        LIBS adf::openvdb adf::trace)
    target_compile_definitions(test_fuzz_regressions PRIVATE
        ADF_FUZZ_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
endif()
