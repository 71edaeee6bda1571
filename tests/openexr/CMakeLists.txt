if(TARGET adf_openexr)
    adf_add_test(test_openexr LABEL cpu SOURCES test_exr_image.cpp
        LIBS adf::openexr adf::trace adf_render_test_util)
    target_compile_definitions(test_openexr PRIVATE
        ADF_EXR_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
endif()
