# A project outside adf that uses the installed library, as a C++ user would:
#     cmake --install build --prefix /tmp/adf
#     cmake -S examples/cpp -B /tmp/adf-example -DCMAKE_PREFIX_PATH=/tmp/adf
#     cmake --build /tmp/adf-example && /tmp/adf-example/adf_example torus.png
# scripts/test_install.sh does exactly this in CI.
cmake_minimum_required(VERSION 3.21)
project(adf_example LANGUAGES CXX)

# adf::core always; adf::openvdb and adf::trace when the install has them (the default).
find_package(adf 0.1 CONFIG REQUIRED OPTIONAL_COMPONENTS openvdb trace)

add_executable(adf_example main.cpp)
target_link_libraries(adf_example PRIVATE adf::core)
target_compile_definitions(adf_example PRIVATE ADF_EXAMPLE_VERSION="${adf_VERSION}")
if(adf_openvdb_FOUND)
    target_link_libraries(adf_example PRIVATE adf::openvdb)
    target_compile_definitions(adf_example PRIVATE ADF_EXAMPLE_HAVE_OPENVDB)
endif()
if(adf_trace_FOUND)
    target_link_libraries(adf_example PRIVATE adf::trace)
    target_compile_definitions(adf_example PRIVATE ADF_EXAMPLE_HAVE_TRACE)
endif()
