# speaku2::formats — exporters (MEL, .anim, Blender, glTF, TextGrid, Rhubarb, ARKit…) and the
# generated demo head. Depends on core only.
file(GLOB formats_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
if(NOT formats_sources)  # until the module's first source lands
  set(formats_sources "${PROJECT_SOURCE_DIR}/cmake/empty.cpp")
endif()
add_library(speaku2_formats ${formats_sources})
add_library(speaku2::formats ALIAS speaku2_formats)
target_include_directories(speaku2_formats PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                           PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(speaku2_formats PUBLIC speaku2::core PRIVATE Eigen3::Eigen speaku2_warnings)
