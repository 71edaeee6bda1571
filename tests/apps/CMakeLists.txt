# End-to-end tests of the `adf` program: real files in a temporary folder, exit codes, messages,
# no output left behind on failure, output == input refused.
if(NOT TARGET adf OR NOT TARGET adf::openvdb)
    return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/openvdb/test_data.cmake)

add_executable(make_cli_inputs make_cli_inputs.cpp)
target_link_libraries(make_cli_inputs PRIVATE adf::openvdb)

set(_work ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
add_test(NAME cli.inputs COMMAND ${CMAKE_COMMAND} -E make_directory ${_work}/inputs)
add_test(NAME cli.inputs_vdb COMMAND make_cli_inputs ${_work}/inputs)
set_tests_properties(cli.inputs PROPERTIES FIXTURES_SETUP cli_dir LABELS cpu)
set_tests_properties(cli.inputs_vdb PROPERTIES FIXTURES_SETUP cli_inputs FIXTURES_REQUIRED cli_dir
    LABELS cpu)

set(_cases help usage convert_mesh convert_vdb depth15 open_mesh bad_input corrupt_vdb same_file
        check_fails export_errors export_nvdb output_formats digest frames_patterns frames_skip
        frames_errors mesh)
if(TARGET adf_render) # `adf render` of a sequence, on the CPU and through OpenGL
    list(APPEND _cases frames_render open_mesh_render distance_only)
endif()
if(TARGET adf::tetgen)
    list(APPEND _cases tetmesh tetmesh_errors)
endif()
foreach(case ${_cases})
    add_test(NAME cli.${case}
        COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:adf>
                ${ADF_TEST_MESH_DIR} ${_work}/inputs ${_work}/${case})
    set_tests_properties(cli.${case} PROPERTIES FIXTURES_REQUIRED cli_inputs LABELS cpu TIMEOUT 120)
endforeach()
if(TEST cli.frames_render)
    set_tests_properties(cli.frames_render cli.distance_only PROPERTIES LABELS gl)
endif()
set_tests_properties(cli.depth15 PROPERTIES LABELS "cpu;hardcase") # depth 15 by the CLI

# `adf convert` and `adf export` killed (SIGKILL) at seeded random moments while writing onto an
# existing output: the old file or a complete new one, never a broken one; stale temporaries
# removed by the next run.
add_test(NAME interrupted_write
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupted_write.sh $<TARGET_FILE:adf>
            ${ADF_TEST_MESH_DIR} ${CMAKE_CURRENT_BINARY_DIR}/interrupted_write 15)
set_tests_properties(interrupted_write PROPERTIES LABELS cpu TIMEOUT 300)
