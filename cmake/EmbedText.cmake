# kerf_embed_text(TARGET HEADER rel/path.hpp NAMESPACE ns FILES a.py b.py ...)
# Embeds text files (the Python figure scripts) into TARGET at build time: a generated
# header HEADER (under the build tree's generated/ folder, on TARGET's include path)
# holds each file as `inline constexpr std::string_view k<Name>`, Name the file's stem
# in CamelCase (run_figures.py -> kRunFigures). The header is regenerated whenever a file
# changes, so the binary carries the scripts and looks up no file at run time.
function(kerf_embed_text target)
  cmake_parse_arguments(KE "" "HEADER;NAMESPACE" "FILES" ${ARGN})
  set(out ${PROJECT_BINARY_DIR}/generated/${KE_HEADER})
  set(abs)
  foreach(f ${KE_FILES})
    list(APPEND abs ${PROJECT_SOURCE_DIR}/${f})
  endforeach()
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAMESPACE=${KE_NAMESPACE} -DROOT=${PROJECT_SOURCE_DIR}
            "-DFILES=${abs}"
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTextScript.cmake
    DEPENDS ${abs} ${PROJECT_SOURCE_DIR}/cmake/EmbedTextScript.cmake
    COMMENT "Embedding ${KE_FILES} into ${KE_HEADER}"
    VERBATIM)
  target_sources(${target} PRIVATE ${out})
  target_include_directories(${target} PUBLIC ${PROJECT_BINARY_DIR}/generated)
endfunction()
