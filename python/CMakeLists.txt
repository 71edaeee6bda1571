# python/: the `adf` Python package, a pure-Python API (adf/) around the pybind11 extension _adf
# (src/). The build tree holds an importable package in ${CMAKE_BINARY_DIR}/python/adf (the .py
# files copied there, the extension built next to them): PYTHONPATH=<build>/python. The install
# puts the same package under ${ADF_PYTHON_INSTALL_DIR} (component "python").
if(NOT ADF_BUILD_PYTHON)
    return()
endif()
if(ADF_SANITIZE)
    # An ASan-instrumented extension cannot load into an uninstrumented interpreter.
    message(STATUS "adf: the Python module is not built with ADF_SANITIZE=ON")
    return()
endif()

# Debian's interpreter (PLATFORM.md): scripts/setup.sh passes -DPython_EXECUTABLE=/usr/bin/python3;
# without it, prefer that one too over a python3 found first on PATH (pyenv's cannot import
# Debian's numpy and pyopenvdb).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(ADF_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Folder, relative to the install prefix, that receives the adf package")

set(ADF_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/adf)

# NO_EXTRAS: no LTO (minutes of serial link time over the static libraries for no measured gain).
pybind11_add_module(_adf NO_EXTRAS src/module.cpp src/frame_bindings.cpp)
target_link_libraries(_adf PRIVATE adf::core adf_warnings adf_sanitize)
target_compile_definitions(_adf PRIVATE ADF_PY_VERSION="${PROJECT_VERSION}")
if(TARGET adf::openvdb)
    target_sources(_adf PRIVATE src/vdb_bindings.cpp)
    target_link_libraries(_adf PRIVATE adf::openvdb)
    target_compile_definitions(_adf PRIVATE ADF_PY_HAVE_OPENVDB)
endif()
if(TARGET adf::tetgen)
    target_sources(_adf PRIVATE src/tetgen_bindings.cpp)
    target_link_libraries(_adf PRIVATE adf::tetgen)
    target_compile_definitions(_adf PRIVATE ADF_PY_HAVE_TETGEN)
endif()
if(TARGET adf_trace)
    target_sources(_adf PRIVATE src/render_bindings.cpp)
    target_link_libraries(_adf PRIVATE adf::trace)
    target_compile_definitions(_adf PRIVATE ADF_PY_HAVE_TRACE)
    if(TARGET adf_render)
        target_link_libraries(_adf PRIVATE adf::render)
        target_compile_definitions(_adf PRIVATE ADF_PY_HAVE_GL)
    endif()
endif()
# Export PyInit__adf only (PLATFORM.md): with OpenVDB's symbols visible, importing adf before
# pyopenvdb crashed inside openvdb::initialize().
set(ADF_PYTHON_EXPORTS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
target_link_options(_adf PRIVATE "LINKER:--version-script=${ADF_PYTHON_EXPORTS}")
set_target_properties(_adf PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${ADF_PYTHON_PACKAGE_DIR}
    LINK_DEPENDS ${ADF_PYTHON_EXPORTS})

# The pure-Python part, copied into the build tree's package (re-copied when a file changes).
set(ADF_PYTHON_FILES
    adf/__init__.py
    adf/_field.py
    adf/_frames.py
    adf/distributed.py
    adf/_arrays.py
    adf/_render.py
    adf/_tetmesh.py
    adf/plots.py
    adf/_adf.pyi
    adf/py.typed)
foreach(file ${ADF_PYTHON_FILES})
    configure_file(${file} ${CMAKE_BINARY_DIR}/python/${file} COPYONLY)
endforeach()

install(TARGETS _adf LIBRARY DESTINATION ${ADF_PYTHON_INSTALL_DIR}/adf COMPONENT python)
install(FILES ${ADF_PYTHON_FILES} DESTINATION ${ADF_PYTHON_INSTALL_DIR}/adf COMPONENT python)

if(ADF_BUILD_TESTS)
    enable_testing() # the top level enables testing after adding this folder
    set(env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "MPLBACKEND=Agg" "PYTHONDONTWRITEBYTECODE=1")
    if(TARGET adf) # test_mesh.py compares Field.to_mesh with `adf mesh`
        list(APPEND env "ADF_PROGRAM=$<TARGET_FILE:adf>")
    endif()
    # Run from the build's python folder so `import adf` finds the built package, never python/adf.
    add_test(NAME python_pytest
        COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                ${CMAKE_CURRENT_SOURCE_DIR}/tests
        WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/python)
    set_tests_properties(python_pytest PROPERTIES LABELS python ENVIRONMENT "${env}" TIMEOUT 300)

    file(GLOB examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/*.py)
    foreach(example ${examples})
        get_filename_component(name ${example} NAME_WE)
        set(out ${CMAKE_BINARY_DIR}/python/examples_out/${name})
        add_test(NAME python_example_${name}
            COMMAND ${Python_EXECUTABLE} ${example} --out ${out}
            WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/python)
        set_tests_properties(python_example_${name} PROPERTIES
            LABELS python ENVIRONMENT "${env}" TIMEOUT 120)
    endforeach()

    # `import adf` from an install prefix: install the python component into a scratch prefix
    # and import it from there in a fresh interpreter.
    set(prefix ${CMAKE_BINARY_DIR}/python/install_test)
    add_test(NAME python_install
        COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${prefix}
                -DPYTHON=${Python_EXECUTABLE} -DSITE=${ADF_PYTHON_INSTALL_DIR}
                -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.cmake)
    set_tests_properties(python_install PROPERTIES LABELS python TIMEOUT 120)
endif()
