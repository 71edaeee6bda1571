# The CMake package: `cmake --install <build> --prefix P` puts lib/cmake/adf/adfConfig.cmake,
# adfConfigVersion.cmake and adfTargets.cmake (the adf::core, adf::openvdb, adf::trace, adf::render,
# adf::openexr, adf::tetgen that were built) under P, so another project can
#     find_package(adf 0.1 CONFIG REQUIRED [COMPONENTS openvdb render ...])
#     target_link_libraries(app PRIVATE adf::core adf::openvdb)
# with CMAKE_PREFIX_PATH=P. examples/cpp is such a project; scripts/test_install.sh builds it.
include(CMakePackageConfigHelpers)

set(ADF_INSTALL_CMAKEDIR lib/cmake/adf CACHE STRING
    "Folder, relative to the install prefix, that receives adfConfig.cmake")

# The parts the config offers as components, in dependency order; each is target adf_<part>.
set(ADF_EXPORTED_PARTS)
foreach(part core openvdb trace render openexr tetgen)
    if(TARGET adf_${part})
        list(APPEND ADF_EXPORTED_PARTS ${part})
    endif()
endforeach()

install(EXPORT adfTargets NAMESPACE adf:: DESTINATION ${ADF_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/adfConfig.cmake.in
    ${PROJECT_BINARY_DIR}/adfConfig.cmake INSTALL_DESTINATION ${ADF_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/adfConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/adfConfig.cmake ${PROJECT_BINARY_DIR}/adfConfigVersion.cmake
    ${CMAKE_CURRENT_LIST_DIR}/AdfFindOpenVDB.cmake DESTINATION ${ADF_INSTALL_CMAKEDIR})
