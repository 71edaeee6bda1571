# Script mode (cmake -P): assemble one program the way src/render/gl/src/shader_sources.cpp does
# and check it with glslangValidator. A GLSL error fails the build, with the file names put back in
# place of the source-string numbers.
#   -DVALIDATOR=<glslangValidator> -DSTAGE=frag|vert -DDEFINES=<A;B;...> -DOUTPUT=<assembled file>
#   -DFILES=<a;b;...> (absolute paths, in order) -DNAMES=<a;b;...> -DSTAMP=<file touched on success>
set(src "#version 450 core\n#extension GL_ARB_gpu_shader_int64 : enable\n")
foreach(d ${DEFINES}) # NAME or NAME=VALUE
    if(d MATCHES "^([^=]+)=(.*)$")
        string(APPEND src "#define ${CMAKE_MATCH_1} ${CMAKE_MATCH_2}\n")
    else()
        string(APPEND src "#define ${d} 1\n")
    endif()
endforeach()
list(LENGTH FILES count)
math(EXPR last "${count} - 1")
foreach(i RANGE ${last})
    list(GET FILES ${i} file)
    file(READ "${file}" text)
    math(EXPR n "${i} + 1")
    string(APPEND src "#line 1 ${n}\n${text}\n")
endforeach()
file(WRITE "${OUTPUT}" "${src}")
execute_process(COMMAND "${VALIDATOR}" -S ${STAGE} "${OUTPUT}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
    set(log "${out}${err}")
    foreach(i RANGE ${last})
        list(GET NAMES ${i} name)
        math(EXPR n "${i} + 1")
        string(REGEX REPLACE "(ERROR|WARNING): ${n}:([0-9]+)" "\\1: shaders/${name}:\\2" log "${log}")
    endforeach()
    message(FATAL_ERROR "GLSL check failed (${STAGE}, defines: ${DEFINES}):\n${log}")
endif()
file(WRITE "${STAMP}" "ok\n")
