# adf_find_openvdb([REQUIRED]): find OpenVDB 10 (OpenVDB::openvdb) and its TBB and OpenEXR. The one
# place that does, included by plugins/openvdb, bench/ and the installed adfConfig.cmake.
#
# OpenVDB installs no package config, only a find module: FindOpenVDB.cmake in <libdir>/cmake/OpenVDB
# beside libopenvdb (Debian: /usr/lib/<multiarch>/cmake/OpenVDB), a folder CMake does not search.
# We find the library with find_library, which knows the multiarch folders and CMAKE_PREFIX_PATH,
# and take the module from the cmake/OpenVDB folder beside it (ADF_OPENVDB_MODULE_DIR overrides).
# TBB and OpenEXR are found by CONFIG first: that folder also holds older FindTBB / FindOpenEXR
# modules that must not win, so it is on CMAKE_MODULE_PATH only while find_package(OpenVDB) runs.
# Sets OpenVDB_FOUND; with REQUIRED, a failure is fatal.
include_guard(GLOBAL)

macro(adf_find_openvdb)
    set(_adf_ovdb_required ${ARGN})
    find_package(TBB CONFIG ${_adf_ovdb_required})
    find_package(OpenEXR CONFIG QUIET)
    if(NOT ADF_OPENVDB_MODULE_DIR)
        find_library(ADF_OPENVDB_LIBRARY openvdb)
        if(ADF_OPENVDB_LIBRARY)
            get_filename_component(_adf_ovdb_libdir "${ADF_OPENVDB_LIBRARY}" DIRECTORY)
        endif()
        find_path(ADF_OPENVDB_MODULE_DIR FindOpenVDB.cmake
            HINTS "${_adf_ovdb_libdir}/cmake/OpenVDB" NO_DEFAULT_PATH
            DOC "Folder holding OpenVDB's FindOpenVDB.cmake")
    endif()
    if(ADF_OPENVDB_MODULE_DIR)
        set(_adf_ovdb_module_path "${CMAKE_MODULE_PATH}")
        list(APPEND CMAKE_MODULE_PATH "${ADF_OPENVDB_MODULE_DIR}")
        find_package(OpenVDB 10 ${_adf_ovdb_required})
        set(CMAKE_MODULE_PATH "${_adf_ovdb_module_path}")
    elseif(_adf_ovdb_required)
        message(FATAL_ERROR "adf: OpenVDB's FindOpenVDB.cmake not found (looked beside "
            "'${ADF_OPENVDB_LIBRARY}' in cmake/OpenVDB); set ADF_OPENVDB_MODULE_DIR, or "
            "ADF_PLUGIN_OPENVDB=OFF")
    else()
        set(OpenVDB_FOUND FALSE)
    endif()
endmacro()
