# adf::openexr: EXR images of renders with their AOVs (colour, depth, normal, level, iterations).
if(NOT ADF_PLUGIN_OPENEXR)
    return()
endif()
find_package(OpenEXR CONFIG REQUIRED)

add_library(adf_openexr STATIC src/exr_image.cpp)
add_library(adf::openexr ALIAS adf_openexr)
target_include_directories(adf_openexr PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_link_libraries(adf_openexr PUBLIC adf_trace PRIVATE OpenEXR::OpenEXR
    $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)
set_target_properties(adf_openexr PROPERTIES EXPORT_NAME openexr)
install(TARGETS adf_openexr EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
