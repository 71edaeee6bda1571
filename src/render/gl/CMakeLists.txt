# src/render/gl: adf_render (adf::render), the OpenGL 4.5 ray caster, its EGL offscreen context and
# the embedded shaders. Headers: <adf/gl/...>.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

# Shaders: embedded into the binary at build time; checked with glslangValidator when installed.
# The parts of each program, in order, are listed here only: the embedding writes them into the
# binary for shader_sources.cpp, and the glslang checks assemble the same lists.
set(ADF_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(raycast_parts layout.h hash.h cell_search.h normals.h shading.h ray_cell.h ray_walk.h
    common_query.glsl common_ray.glsl raycast_trace.glsl)
set(programs raycast.vert raycast.frag raycast.comp)
set(parts_raycast.vert raycast.vert)
set(parts_raycast.frag ${raycast_parts} raycast.frag)
set(parts_raycast.comp ${raycast_parts} raycast.comp)
# adf_shader_paths(<out> <names...>): the files of shader parts (headers are under include/).
function(adf_shader_paths out)
    set(paths)
    foreach(name ${ARGN})
        if(name MATCHES "\\.h$")
            list(APPEND paths ${ADF_SHADER_DIR}/include/adf/gpu/${name})
        else()
            list(APPEND paths ${ADF_SHADER_DIR}/${name})
        endif()
    endforeach()
    set(${out} ${paths} PARENT_SCOPE)
endfunction()
set(shader_names)
set(program_args)
foreach(program ${programs})
    list(APPEND shader_names ${parts_${program}})
    string(REPLACE ";" "," parts "${parts_${program}}")
    list(APPEND program_args "${program}=${parts}")
endforeach()
list(REMOVE_DUPLICATES shader_names)
adf_shader_paths(shader_files ${shader_names})
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(OUTPUT ${embedded}
    COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${embedded}" "-DFILES=${shader_files}"
            "-DNAMES=${shader_names}" "-DPROGRAMS=${program_args}"
            -P ${PROJECT_SOURCE_DIR}/cmake/AdfEmbedShaders.cmake
    DEPENDS ${shader_files} ${PROJECT_SOURCE_DIR}/cmake/AdfEmbedShaders.cmake
    COMMENT "Embedding shaders" VERBATIM)

include(${PROJECT_SOURCE_DIR}/cmake/AdfShaderCheck.cmake)
set(shader_checks)
find_program(ADF_GLSLANG_VALIDATOR glslangValidator)
if(ADF_GLSLANG_VALIDATOR)
    adf_shader_paths(frag_files ${parts_raycast.frag})
    # Every effect off, every effect on, and the other normal modes: each #if branch is compiled.
    set(variants "none" "ADF_EFFECT_OFFSET,ADF_EFFECT_LOD,ADF_EFFECT_LEVEL_COLOR,ADF_EFFECT_SCALED_STEP,ADF_EFFECT_AOVS"
        "ADF_EFFECT_CELL_NORMALS,ADF_EFFECT_ITERATION_COLOR,ADF_EFFECT_AOVS"
        "ADF_EFFECT_SOFT_SHADOWS,ADF_EFFECT_AO,ADF_EFFECT_OFFSET,ADF_EFFECT_AOVS"
        "ADF_EFFECT_MORPH,ADF_VOLUMES=2,ADF_EFFECT_ROOT_CELLS,ADF_EFFECT_AOVS"
        "ADF_EFFECT_MORPH,ADF_VOLUMES=2,ADF_EFFECT_ROOT_CELLS,ADF_EFFECT_CELL_NORMALS,ADF_EFFECT_LOD,ADF_BOUNDS_CHECK"
        "ADF_EFFECT_ROOT_CELLS,ADF_EFFECT_LOD,ADF_BOUNDS_CHECK,ADF_NO_INT64"
        "ADF_EFFECT_FIELD_NORMALS,ADF_EFFECT_ROOT_CELLS,ADF_EFFECT_AOVS"
        "ADF_EFFECT_MORPH,ADF_VOLUMES=2,ADF_EFFECT_ROOT_CELLS,ADF_EFFECT_FIELD_NORMALS_B,ADF_EFFECT_AOVS")
    set(i 0)
    foreach(variant ${variants})
        string(REPLACE "," ";" defines "${variant}")
        if(variant STREQUAL "none")
            set(defines "")
        endif()
        adf_check_shader(shader_checks raycast_${i} STAGE frag DEFINES ${defines}
            FILES ${frag_files} NAMES ${parts_raycast.frag} LABEL "raycast.frag (${variant})")
        math(EXPR i "${i} + 1")
    endforeach()
    adf_shader_paths(vert_files ${parts_raycast.vert})
    adf_check_shader(shader_checks raycast_vert STAGE vert FILES ${vert_files}
        NAMES ${parts_raycast.vert} LABEL raycast.vert)
    adf_shader_paths(comp_files ${parts_raycast.comp})
    adf_check_shader(shader_checks raycast_comp STAGE comp DEFINES ADF_EFFECT_LOD FILES ${comp_files}
        NAMES ${parts_raycast.comp} LABEL raycast.comp)
endif()
add_custom_target(adf_shader_check DEPENDS ${shader_checks})

add_library(adf_render
    src/gl_context.cpp
    src/gl_renderer.cpp
    src/gpu_adf.cpp
    src/program_cache.cpp
    src/shader_sources.cpp
    ${embedded})
add_library(adf::render ALIAS adf_render)
add_dependencies(adf_render adf_shader_check)
target_include_directories(adf_render PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_link_libraries(adf_render PUBLIC adf::trace PkgConfig::EPOXY
    PRIVATE $<BUILD_INTERFACE:adf_warnings> $<BUILD_INTERFACE:adf_sanitize>)
set_target_properties(adf_render PROPERTIES EXPORT_NAME render)
install(TARGETS adf_render EXPORT adfTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
