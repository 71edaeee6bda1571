# Render tests. `cpu`: the CPU reference tracer (no context). `gl`: the OpenGL ray caster on an
# EGL offscreen context (llvmpipe in CI); a missing context is a failure, never a skip.
add_library(adf_render_test_util STATIC render_test_util.cpp)
target_link_libraries(adf_render_test_util PUBLIC adf::trace GTest::gtest adf_warnings)
target_include_directories(adf_render_test_util PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(adf_render_test_util PUBLIC
    ADF_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden"
    ADF_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")

adf_add_test(test_render_cpu LABEL cpu
    SOURCES test_cpu_tracer.cpp test_hard_cases.cpp test_exact_hits.cpp test_empty_space.cpp
    LIBS adf_render_test_util adf_reference_trace adf::trace)

if(TARGET adf_render)
    adf_add_test(test_render_gl LABEL gl SOURCES test_gl_render.cpp
        LIBS adf_render_test_util adf::render)
endif()

if(TARGET adf-view)
    adf_add_test(test_viewer LABEL gl SOURCES test_viewer.cpp
        LIBS adf_render_test_util adf::render)
    target_compile_definitions(test_viewer PRIVATE ADF_VIEW_EXE="$<TARGET_FILE:adf-view>")
    add_dependencies(test_viewer adf-view)
endif()

if(TARGET adf)
    add_test(NAME example_scenes
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_example_scenes.sh $<TARGET_FILE:adf>
                ${PROJECT_SOURCE_DIR}/examples/scenes ${CMAKE_CURRENT_BINARY_DIR}/output/scenes)
    set_tests_properties(example_scenes PROPERTIES LABELS cpu)
endif()

if(TARGET adf AND TARGET adf_render)
    add_test(NAME cli_render
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_render.sh $<TARGET_FILE:adf>
                ${CMAKE_CURRENT_BINARY_DIR}/output/cli_render)
    set_tests_properties(cli_render PROPERTIES LABELS gl)
endif()
