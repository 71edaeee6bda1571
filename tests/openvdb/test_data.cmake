# Unpacks the real meshes the OpenVDB and CLI tests use from Debian's libcgal-demo package into
# ${CMAKE_BINARY_DIR}/data/meshes (once per build tree) and sets ADF_TEST_MESH_DIR.
set(ADF_CGAL_DATA /usr/share/doc/libcgal-dev/data.tar.gz CACHE FILEPATH
    "CGAL's data tarball (Debian package libcgal-demo) holding data/meshes/*.off")
set(ADF_TEST_MESHES armadillo.off fandisk.off knot1.off elephant-with-holes.off pig.stl
    sphere.ply sphere.stl b9.ply colored_tetra.ply cylinder.off plane.off)
set(ADF_TEST_MESH_DIR ${CMAKE_BINARY_DIR}/data/meshes)
set(_missing FALSE)
foreach(m ${ADF_TEST_MESHES})
    if(NOT EXISTS ${ADF_TEST_MESH_DIR}/${m})
        set(_missing TRUE)
    endif()
endforeach()
if(_missing)
    if(NOT EXISTS ${ADF_CGAL_DATA})
        message(FATAL_ERROR "The OpenVDB tests need the real meshes in ${ADF_CGAL_DATA}, which is "
            "missing. Install Debian's libcgal-demo (apt-get install libcgal-demo), point "
            "-DADF_CGAL_DATA=<path to data.tar.gz> at a copy, or configure with "
            "-DADF_BUILD_TESTS=OFF.")
    endif()
    set(_patterns)
    foreach(m ${ADF_TEST_MESHES})
        list(APPEND _patterns data/meshes/${m})
    endforeach()
    file(ARCHIVE_EXTRACT INPUT ${ADF_CGAL_DATA} DESTINATION ${CMAKE_BINARY_DIR}
        PATTERNS ${_patterns})
    foreach(m ${ADF_TEST_MESHES})
        if(NOT EXISTS ${ADF_TEST_MESH_DIR}/${m})
            message(FATAL_ERROR "${ADF_CGAL_DATA} has no data/meshes/${m}")
        endif()
    endforeach()
endif()
