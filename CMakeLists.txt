cmake_minimum_required(VERSION 3.21)
project(adf VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "GPU-friendly adaptively sampled distance fields for OpenVDB level sets")

option(ADF_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(ADF_BUILD_APPS "Build the adf command-line program" ON)
option(ADF_BUILD_RENDER "Build the OpenGL renderer" ON)
option(ADF_BUILD_VIEWER "Build the GLFW viewer adf-view" ON)
option(ADF_BUILD_PYTHON "Build the Python module" ON)
option(ADF_BUILD_BENCHMARKS "Build the benchmarks" OFF)
option(ADF_PLUGIN_OPENVDB "Build the OpenVDB plugin" ON)
option(ADF_PLUGIN_OPENEXR "Build the OpenEXR plugin" ON)
option(ADF_PLUGIN_TETGEN "Build the TetGen plugin (adf tetmesh)" ON)
option(ADF_WERROR "Treat warnings as errors" OFF)
option(ADF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ADF_BUILD_FUZZERS "Build the libFuzzer harnesses of tests/fuzz (needs clang)" OFF)

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(adf_warnings INTERFACE)
target_compile_options(adf_warnings INTERFACE
    "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra;-Wpedantic;-Wshadow>"
    "$<$<CXX_COMPILER_ID:MSVC>:/W4;/permissive->"
    "$<$<BOOL:${ADF_WERROR}>:$<IF:$<CXX_COMPILER_ID:MSVC>,/WX,-Werror>>")

add_library(adf_sanitize INTERFACE)
if(ADF_BUILD_FUZZERS)
    # Our own code gets libFuzzer's coverage and the sanitizers; the harnesses add the fuzzer's main.
    target_compile_options(adf_sanitize INTERFACE
        -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
    target_link_options(adf_sanitize INTERFACE -fsanitize=address,undefined)
elseif(ADF_SANITIZE)
    target_compile_options(adf_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(adf_sanitize INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src/adf)

# Each part below is optional and skipped cleanly when its folder is absent.
foreach(part plugins/openvdb plugins/openexr plugins/tetgen src/render src/apps python)
    if(EXISTS ${PROJECT_SOURCE_DIR}/${part}/CMakeLists.txt)
        add_subdirectory(${part})
    endif()
endforeach()

# The ray casters' brute-force reference: the oracle of the tests and of bench/false_misses.cpp,
# test support that is not installed.
if((ADF_BUILD_TESTS OR ADF_BUILD_BENCHMARKS) AND TARGET adf_trace)
    add_subdirectory(tests/reference)
endif()

if(ADF_BUILD_TESTS)
    enable_testing()
    find_package(GTest CONFIG REQUIRED)
    include(GoogleTest)
    add_subdirectory(tests)
endif()

if(ADF_BUILD_FUZZERS)
    enable_testing()
    add_subdirectory(tests/fuzz)
endif()

if(ADF_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
endif()

# The installed CMake package (adfConfig.cmake, adf:: targets): after every part is added.
include(cmake/AdfInstall.cmake)
