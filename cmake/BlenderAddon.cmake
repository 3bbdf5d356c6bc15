# speaku2_blender_addon(TARGET <target> SOURCE <addon folder> DATA <core/data folder>)
#
# Packages the Blender add-on as speaku2_addon.zip in the build folder (the zip Blender's
# Preferences > Add-ons > Install takes: one folder speaku2_addon/ with __init__.py) and embeds
# it in TARGET, so `speaku2 blender-addon -o DIR` writes the add-on that matches the binary.
# The zip carries copies of DATA's schemas/ and maps/ (the map guess reads them). Rebuilt on
# every build in which an add-on or data file changed; the files' times are fixed, so the same
# sources give the same zip.
function(speaku2_blender_addon)
  cmake_parse_arguments(ARG "" "TARGET;SOURCE;DATA" "" ${ARGN})
  # bl_info's version is the project's: a mismatch would make the binary's version check lie.
  file(READ "${ARG_SOURCE}/__init__.py" init)
  string(REGEX MATCH "\"version\": \\(([0-9]+), ([0-9]+), ([0-9]+)\\)" _ "${init}")
  if(NOT "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}" STREQUAL PROJECT_VERSION)
    message(FATAL_ERROR "${ARG_SOURCE}/__init__.py: bl_info version ${CMAKE_MATCH_1}.${CMAKE_MATCH_2}."
                        "${CMAKE_MATCH_3} is not the project's ${PROJECT_VERSION}; make them the same")
  endif()
  file(GLOB_RECURSE addon_files CONFIGURE_DEPENDS "${ARG_SOURCE}/*.py" "${ARG_SOURCE}/data/*"
       "${ARG_DATA}/schemas/*.tsv" "${ARG_DATA}/maps/*.tsv" "${ARG_DATA}/emotions/*.tsv")
  list(FILTER addon_files EXCLUDE REGEX "__pycache__")
  set(zip "${CMAKE_BINARY_DIR}/speaku2_addon.zip")
  set(cpp "${CMAKE_CURRENT_BINARY_DIR}/blender_addon_zip.cpp")
  add_custom_command(
    OUTPUT "${zip}" "${cpp}"
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${ARG_SOURCE} -DDATA=${ARG_DATA}
            -DSTAGE=${CMAKE_CURRENT_BINARY_DIR}/blender_addon -DZIP=${zip} -DCPP=${cpp}
            -P "${PROJECT_SOURCE_DIR}/cmake/BlenderAddonGen.cmake"
    DEPENDS ${addon_files} "${PROJECT_SOURCE_DIR}/cmake/BlenderAddonGen.cmake"
    COMMENT "Packaging the Blender add-on (speaku2_addon.zip)"
    VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE "${cpp}")
endfunction()
