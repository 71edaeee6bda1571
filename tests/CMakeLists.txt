# The hard-case suite (`ctest -L hardcase`): tests, wherever they live, that each assert a number
# on a case where naive implementations break (thin features, sharp edges, deep trees, far or
# tiny or huge coordinates, isovalues beyond the band, cameras inside, barely overlapping morphs).
# Each keeps its stage's label too.
set(ADF_HARDCASE_TESTS
    HardCase.*
    BuildDeep.Depth15SmallFeatureHasUniqueIdentifiers
    RoundTrip.FandiskSharpEdges
    RoundTrip.KnotThinTubes
    RoundTrip.FarFromOrigin
    Isovalue.BeyondTheBand
    CpuTracer.FarFromTheOriginRendersLikeAtTheOrigin
    CpuTracer.IsovalueBeyondTheAdfIsAClearError
    CpuTracer.GrazingRaysStopAtTheIterationCap
    CpuTracer.CameraInsideTheBoxSeesTheSurface
    CpuTracer.CameraInsideTheSolidHitsAtTheEye
    CpuTracer.DeepAdfRendersPastLevel12)
list(JOIN ADF_HARDCASE_TESTS ":" ADF_HARDCASE_FILTER)

# One executable per stage, labelled cpu / gl / slow (and hardcase, see above).
function(adf_add_test name)
    cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
        adf_warnings adf_sanitize)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    gtest_discover_tests(${name} TEST_FILTER "-${ADF_HARDCASE_FILTER}"
        PROPERTIES LABELS "${T_LABEL}" DISCOVERY_TIMEOUT 60)
    # The hard cases are discovered apart and labelled by a CTest include file, after discovery
    # (gtest_discover_tests cannot pass a list of labels).
    gtest_discover_tests(${name} TEST_FILTER "${ADF_HARDCASE_FILTER}" TEST_LIST ${name}_HARDCASE
        DISCOVERY_TIMEOUT 60)
    set(labels ${CMAKE_CURRENT_BINARY_DIR}/${name}_hardcase_labels.cmake)
    file(WRITE ${labels} "foreach(t \${${name}_HARDCASE})\n"
        "    set_tests_properties(\${t} PROPERTIES LABELS \"${T_LABEL};hardcase\")\nendforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels})
endfunction()

add_subdirectory(core)
# The other stages' tests, when their folder and the target they test are both there.
foreach(pair "openvdb:adf_openvdb" "render:adf_trace" "openexr:adf_openexr" "tetgen:adf_tetgen"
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
