# The pipeline library (the main job, shared by `sync` and `batch`) and the speaku2 CLI.
# Each subcommand lives in its own cmd_*.cpp and only parses arguments and calls libraries.
file(GLOB pipeline_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/src/*.cpp")
if(NOT pipeline_sources)  # until the first source lands
  set(pipeline_sources "${PROJECT_SOURCE_DIR}/cmake/empty.cpp")
endif()
add_library(speaku2_pipeline ${pipeline_sources})
add_library(speaku2::pipeline ALIAS speaku2_pipeline)
target_include_directories(speaku2_pipeline PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/include"
                                            PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/src")
target_link_libraries(speaku2_pipeline PUBLIC speaku2::core speaku2::audio speaku2::align
                      speaku2::formats PRIVATE speaku2_warnings)

file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(speaku2 ${app_sources})
target_link_libraries(speaku2 PRIVATE speaku2::pipeline speaku2_editor CLI11::CLI11 speaku2_warnings)
install(TARGETS speaku2 RUNTIME DESTINATION bin)
# The Blender add-on's zip, embedded for `speaku2 blender-addon` (docs/blender.md).
include(${PROJECT_SOURCE_DIR}/cmake/BlenderAddon.cmake)
speaku2_blender_addon(TARGET speaku2 SOURCE "${PROJECT_SOURCE_DIR}/formats/blender/speaku2_addon"
                      DATA "${PROJECT_SOURCE_DIR}/core/data")
