# Benchmarks: built only with ADF_BUILD_BENCHMARKS (scripts/test.sh turns it on for the bench_smoke
# test); scripts/bench.sh runs them and writes docs/.
add_executable(adf_sweep_analytic sweep_analytic.cpp)
target_link_libraries(adf_sweep_analytic PRIVATE adf::core adf_warnings)
add_executable(adf_brick_potential brick_potential.cpp)
target_link_libraries(adf_brick_potential PRIVATE adf::core adf_warnings)

# A distance-only ADF's shading and frame time against its stored normals (bench/field_normals.sh).
if(TARGET adf::trace)
    add_executable(adf_field_normals field_normals.cpp)
    target_link_libraries(adf_field_normals PRIVATE adf::core adf::trace adf_warnings)
    if(TARGET adf::render)
        target_link_libraries(adf_field_normals PRIVATE adf::render)
        target_compile_definitions(adf_field_normals PRIVATE ADF_BENCH_HAVE_GL)
    endif()
endif()

find_package(benchmark CONFIG REQUIRED)
add_executable(adf_bench_core bench_core.cpp)
target_link_libraries(adf_bench_core PRIVATE adf::core benchmark::benchmark adf_warnings)

foreach(part bench_vdb.cmake)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part})
        include(${CMAKE_CURRENT_SOURCE_DIR}/${part})
    endif()
endforeach()
