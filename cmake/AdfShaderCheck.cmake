# adf_check_shader(<stamps> <name> STAGE <frag|vert|comp> [DEFINES <A;B=1...>] FILES <paths...>
#                  NAMES <names...> LABEL <text>)
# Adds a build step that assembles FILES (in order, with DEFINES) the way the program loader does
# and checks the result with glslangValidator (cmake/AdfCheckShaders.cmake, in script mode), so a
# GLSL error fails the build; appends the step's stamp file to the list variable <stamps>.
function(adf_check_shader stamps name)
    cmake_parse_arguments(PARSE_ARGV 2 arg "" "STAGE;LABEL" "DEFINES;FILES;NAMES")
    set(stamp ${CMAKE_CURRENT_BINARY_DIR}/shader_check_${name}.stamp)
    add_custom_command(OUTPUT ${stamp}
        COMMAND ${CMAKE_COMMAND} "-DVALIDATOR=${ADF_GLSLANG_VALIDATOR}" -DSTAGE=${arg_STAGE}
                "-DDEFINES=${arg_DEFINES}"
                "-DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.${arg_STAGE}"
                "-DFILES=${arg_FILES}" "-DNAMES=${arg_NAMES}" "-DSTAMP=${stamp}"
                -P ${PROJECT_SOURCE_DIR}/cmake/AdfCheckShaders.cmake
        DEPENDS ${arg_FILES} ${PROJECT_SOURCE_DIR}/cmake/AdfCheckShaders.cmake
        COMMENT "Checking ${arg_LABEL} with glslangValidator" VERBATIM)
    set(${stamps} ${${stamps}} ${stamp} PARENT_SCOPE)
endfunction()
