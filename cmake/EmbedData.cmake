# speaku2_embed_data(TARGET <target> DIR <dir> NAMESPACE <ns>)
#
# Embeds every file below DIR into a generated C++ source added to TARGET, so the binary carries
# its rules, schemas and maps wherever it is copied. The generator runs on every build in which a
# data file changed (and re-globs on every build via CONFIGURE_DEPENDS), so adding a data file
# needs no code change. Lookup: speaku2::core::embeddedData("schemas/ten.tsv").
function(speaku2_embed_data)
  cmake_parse_arguments(ARG "" "TARGET;DIR" "" ${ARGN})
  file(GLOB_RECURSE data_files CONFIGURE_DEPENDS RELATIVE "${ARG_DIR}" "${ARG_DIR}/*")
  list(FILTER data_files EXCLUDE REGEX "(^|/)\\.|~$|README")
  list(SORT data_files)
  set(abs_files "")
  foreach(f IN LISTS data_files)
    list(APPEND abs_files "${ARG_DIR}/${f}")
  endforeach()
  set(out "${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cpp")
  string(REPLACE ";" "|" files_arg "${data_files}")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DDIR=${ARG_DIR} "-DFILES=${files_arg}" -DOUT=${out}
            -P "${PROJECT_SOURCE_DIR}/cmake/EmbedDataGen.cmake"
    DEPENDS ${abs_files} "${PROJECT_SOURCE_DIR}/cmake/EmbedDataGen.cmake"
    COMMENT "Embedding data files from ${ARG_DIR}"
    VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE "${out}")
endfunction()
