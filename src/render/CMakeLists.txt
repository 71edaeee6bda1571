# src/render: the ray casters of packed ADFs (Bastos & Celes 2008, section 4), one library a room:
#   trace/ adf_trace  (adf::trace):  cameras, scenes, frame set-up, images/PNG, the CPU tracer; no GL
#   gl/    adf_render (adf::render): the OpenGL 4.5 ray caster, EGL offscreen context, embedded shaders
add_subdirectory(trace)
if(ADF_BUILD_RENDER)
    add_subdirectory(gl)
endif()
