# CTest python_install: install the "python" component into PREFIX and import adf from there in a
# fresh interpreter that cannot see the build tree.
# Arguments: BUILD_DIR, PREFIX, PYTHON, SITE (package folder relative to PREFIX).
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --component python --prefix ${PREFIX}
    RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install --component python failed (${rc})")
endif()
set(code "import sys\nimport adf\nassert adf.__file__.startswith(sys.argv[1]), adf.__file__\nfield = adf.shape('sphere', max_depth=4)\nprint('ok', adf.__file__, field.mode, field.error_bound)\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PREFIX}/${SITE} ${PYTHON} -c "${code}"
            ${PREFIX}
    WORKING_DIRECTORY ${PREFIX}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "^ok ")
    message(FATAL_ERROR "import adf from ${PREFIX}/${SITE} failed (${rc})")
endif()
