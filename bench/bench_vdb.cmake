# The benchmarks against OpenVDB and NanoVDB, included by bench/CMakeLists.txt. They need
# the OpenVDB plugin (mesh -> level set -> extended field -> ADF); the ray-casting and frame-time
# parts use the renderer's CPU tracer (adf::trace) and GL ray caster (adf::render) when built.
# scripts/bench.sh builds them into build-bench/ and writes docs/BENCHMARKS.md.
if(NOT TARGET adf::openvdb)
    message(STATUS "bench: adf::openvdb not built (ADF_PLUGIN_OPENVDB=OFF); skipping the VDB benchmarks")
    return()
endif()

# OpenVDB as the plugin finds it (cmake/AdfFindOpenVDB.cmake). NanoVDB is header-only.
include(${PROJECT_SOURCE_DIR}/cmake/AdfFindOpenVDB.cmake)
adf_find_openvdb(REQUIRED)
find_path(ADF_NANOVDB_INCLUDE nanovdb/NanoVDB.h REQUIRED)

# What a conversion costs from 128 to 2048 voxels against OpenVDB's own level-set time
# (bench/growth.py).
add_executable(adf_growth growth.cpp)
target_link_libraries(adf_growth PRIVATE adf::openvdb OpenVDB::openvdb adf_warnings)

# The false-miss count of the cell walk against its brute-force reference.
if(TARGET adf::trace)
    add_executable(adf_false_misses false_misses.cpp)
    target_link_libraries(adf_false_misses PRIVATE adf::openvdb adf::trace adf_reference_trace
        adf_warnings)
endif()

foreach(name adf_bench_vdb adf_sweep_vdb)
    if(name STREQUAL adf_bench_vdb)
        add_executable(${name} bench_vdb.cpp)
        target_link_libraries(${name} PRIVATE benchmark::benchmark)
    else()
        add_executable(${name} sweep_vdb.cpp)
    endif()
    target_include_directories(${name} PRIVATE ${ADF_NANOVDB_INCLUDE})
    target_link_libraries(${name} PRIVATE adf::openvdb OpenVDB::openvdb TBB::tbb adf_warnings)
    if(TARGET adf::trace)
        target_link_libraries(${name} PRIVATE adf::trace)
        target_compile_definitions(${name} PRIVATE ADF_BENCH_HAVE_TRACE)
    endif()
    if(TARGET adf::render)
        target_link_libraries(${name} PRIVATE adf::render)
        target_compile_definitions(${name} PRIVATE ADF_BENCH_HAVE_GL)
    endif()
endforeach()

# The GL ray caster's peers (gl_peers.cpp): their shaders and PNanoVDB.h are read at run time
# from these paths, and checked here with glslangValidator when it is installed, as the ray
# caster's are (adf_check_shader, cmake/AdfShaderCheck.cmake), so a GLSL error fails the build.
if(TARGET adf::render)
    set(ADF_BENCH_PNANOVDB_H ${ADF_NANOVDB_INCLUDE}/nanovdb/PNanoVDB.h)
    target_sources(adf_bench_vdb PRIVATE gl_peers.cpp)
    target_compile_definitions(adf_bench_vdb PRIVATE
        "ADF_BENCH_SHADER_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/shaders\""
        "ADF_BENCH_PNANOVDB_H=\"${ADF_BENCH_PNANOVDB_H}\"")
    if(ADF_GLSLANG_VALIDATOR)
        include(${PROJECT_SOURCE_DIR}/cmake/AdfShaderCheck.cmake)
        set(peer_dir ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
        set(common ${PROJECT_SOURCE_DIR}/shaders/common_ray.glsl
            ${PROJECT_SOURCE_DIR}/shaders/include/adf/gpu/shading.h)
        set(checks)
        foreach(peer dense pnanovdb)
            if(peer STREQUAL dense)
                set(files ${common} ${peer_dir}/peer_dense.glsl ${peer_dir}/peer_trace.frag)
                set(names common_ray.glsl shading.h peer_dense.glsl peer_trace.frag)
                set(defines "")
            else()
                set(files ${common} ${peer_dir}/peer_pnanovdb_buffer.glsl ${ADF_BENCH_PNANOVDB_H}
                    ${peer_dir}/peer_pnanovdb.glsl ${peer_dir}/peer_trace.frag)
                set(names common_ray.glsl shading.h peer_pnanovdb_buffer.glsl PNanoVDB.h
                    peer_pnanovdb.glsl peer_trace.frag)
                set(defines PNANOVDB_GLSL)
            endif()
            adf_check_shader(checks peer_${peer} STAGE frag DEFINES ${defines} FILES ${files}
                NAMES ${names} LABEL "the ${peer}-gl peer shader")
        endforeach()
        add_custom_target(adf_bench_peer_shader_check DEPENDS ${checks})
        add_dependencies(adf_bench_vdb adf_bench_peer_shader_check)
    endif()
endif()

# A smoke run of the whole driver on one tiny input (seconds), writing under the build tree: every
# section of the report is written, its plots exist and no checked point broke the claimed bound.
if(ADF_BUILD_TESTS)
    set(smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke)
    add_test(NAME bench_smoke
        COMMAND bash -c "set -e
            '${PROJECT_SOURCE_DIR}/scripts/bench.sh' --smoke --bin '${CMAKE_CURRENT_BINARY_DIR}' --out '${smoke}'
            for s in '## 1. Accuracy' '### Max depth' '## 2. Memory' '## 3. Point queries' \\
                     '## 4. Ray casting' '## 5. Scaling' 'exceeded the claimed bound: **0**'; do
                grep -qF \"$s\" '${smoke}/BENCHMARKS.md' || { echo \"missing: $s\"; exit 1; }
            done
            for p in error_vs_bytes depth scaling queries; do test -s '${smoke}/bench/'$p.png; done")
    set_tests_properties(bench_smoke PROPERTIES LABELS slow TIMEOUT 120)
endif()

# What the VDB preflight costs against OpenVDB's own read (plugins/openvdb/README.md).
add_executable(adf_vdb_read vdb_read.cpp)
target_include_directories(adf_vdb_read PRIVATE ${PROJECT_SOURCE_DIR}/plugins/openvdb/src)
target_link_libraries(adf_vdb_read PRIVATE adf::openvdb OpenVDB::openvdb adf_warnings)

# bench/gpu.sh end to end in its llvmpipe form (--quick: one tiny input, a 64x64 frame, two timed
# frames), so the GPU script cannot rot: the table must name the GL renderer and give every method
# finite positive times (bench/gpu_table.py --check).
if(ADF_BUILD_TESTS AND TARGET adf::render)
    set(gpu_out ${CMAKE_CURRENT_BINARY_DIR}/gpu_quick)
    add_test(NAME bench_gpu_quick
        COMMAND bash -c "set -e
            rm -rf '${gpu_out}'
            '${PROJECT_SOURCE_DIR}/bench/gpu.sh' --quick --bin '${CMAKE_CURRENT_BINARY_DIR}' --out '${gpu_out}'
            /usr/bin/python3 '${PROJECT_SOURCE_DIR}/bench/gpu_table.py' --check '${gpu_out}/gpu.json'
            for s in '| adf-gl |' '| dense-gl |' '| pnanovdb-gl |' 'GL renderer: **'; do
                grep -qF \"$s\" '${gpu_out}/gpu.md' || { echo \"gpu.md lacks: $s\"; exit 1; }
            done
            head -1 '${gpu_out}/gpu.csv' | grep -q '^gl_renderer,gl_vendor,gl_version,input,'")
    set_tests_properties(bench_gpu_quick PROPERTIES LABELS gl TIMEOUT 120)

    # bench/rays.py likewise (knot1 at 32 voxels, 32x32 frames, one run each): the table must
    # have both views' rows with every method and the summary line.
    set(rays_out ${CMAKE_CURRENT_BINARY_DIR}/rays_quick.md)
    add_test(NAME bench_rays_quick
        COMMAND bash -c "set -e
            rm -f '${rays_out}'
            /usr/bin/python3 '${PROJECT_SOURCE_DIR}/bench/rays.py' --bench '$<TARGET_FILE:adf_bench_vdb>' --meshes '${CMAKE_BINARY_DIR}/data/meshes' --names knot1 --res 32 --frame 32 --repeat 1 --out '${rays_out}' >/dev/null
            for s in '| knot1@32 | front |' '| knot1@32 | iso |' 'CPU tracer: **' '; GL: **'; do
                grep -qF \"$s\" '${rays_out}' || { echo \"rays_quick.md lacks: $s\"; exit 1; }
            done")
    set_tests_properties(bench_rays_quick PROPERTIES LABELS gl TIMEOUT 120)
endif()

# adf mesh against OpenVDB's volumeToMesh on the same level set (bench/mesh_extract.py).
add_executable(adf_mesh_extract mesh_extract.cpp)
target_link_libraries(adf_mesh_extract PRIVATE adf::openvdb OpenVDB::openvdb TBB::tbb adf_warnings)
