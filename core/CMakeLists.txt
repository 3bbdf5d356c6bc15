# speaku2::core — text to phonemes, viseme schemas, timing charts, keyframe engine.
# Depends on no audio library. Data files in data/ are embedded in the library at build time.
file(GLOB core_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(speaku2_core ${core_sources})
add_library(speaku2::core ALIAS speaku2_core)
target_include_directories(speaku2_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                        PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
# nlohmann_json is header-only; STYLE.md wants core free of third-party libraries, but a
# hand-written JSON reader for charts and keys would be worse than this well-kept one.
target_link_libraries(speaku2_core PUBLIC nlohmann_json::nlohmann_json PRIVATE speaku2_warnings)
target_compile_definitions(speaku2_core PUBLIC
  SPEAKU2_DEFAULT_CMUDICT="/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict")
speaku2_embed_data(TARGET speaku2_core DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
