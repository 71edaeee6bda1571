# tests/reference: the brute-force reference tracer (referenceHit, countFalseMisses), the oracle
# the CPU and GL cell walks are tested against (tests/render, tests/openvdb) and that
# bench/false_misses.cpp counts with. Test support, not API: not installed, not exported.
add_library(adf_reference_trace STATIC reference_trace.cpp)
target_include_directories(adf_reference_trace PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(adf_reference_trace PUBLIC adf::trace PRIVATE TBB::tbb adf_warnings
    adf_sanitize)
