# The browser editor (`speaku2 edit`, docs/editor.md): a local HTTP server (cpp-httplib, Debian's
# libcpp-httplib-dev) over the pipeline, and the page it serves, embedded in the binary.
# The page's JavaScript libraries are npm packages pinned in editor/package.json, installed into
# editor/node_modules by scripts/setup.sh (both modes); nothing is fetched at build or run time.
set(web_dir "${CMAKE_CURRENT_SOURCE_DIR}/web")
set(npm_dir "${CMAKE_CURRENT_SOURCE_DIR}/node_modules")
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/package.json" package_json)
string(JSON three_pinned GET "${package_json}" dependencies three)
set(three_package "${npm_dir}/three/package.json")
set(three_found "")
if(EXISTS "${three_package}")
  file(READ "${three_package}" three_json)
  string(JSON three_found GET "${three_json}" version)
endif()
if(NOT three_found STREQUAL three_pinned)
  if(three_found)
    set(three_msg "at version ${three_found}, not the pinned one,")
  else()
    set(three_msg "missing")
  endif()
  message(FATAL_ERROR
    "editor: the npm package three@${three_pinned} (the editor page's 3D view) is ${three_msg} in editor/node_modules. "
    "Install it with: bash scripts/setup.sh demo (or: cd editor && npm ci)")
endif()

# served path = file
set(asset_pairs "")
set(asset_files "")
file(GLOB web_files CONFIGURE_DEPENDS RELATIVE "${web_dir}" "${web_dir}/*.html" "${web_dir}/*.js" "${web_dir}/*.css")
list(SORT web_files)
foreach(f IN LISTS web_files)
  list(APPEND asset_pairs "${f}=${web_dir}/${f}")
  list(APPEND asset_files "${web_dir}/${f}")
endforeach()
foreach(pair IN ITEMS
        "vendor/three.module.js=${npm_dir}/three/build/three.module.min.js"
        "vendor/jsm/loaders/GLTFLoader.js=${npm_dir}/three/examples/jsm/loaders/GLTFLoader.js"
        "vendor/jsm/utils/BufferGeometryUtils.js=${npm_dir}/three/examples/jsm/utils/BufferGeometryUtils.js")
  list(APPEND asset_pairs "${pair}")
  string(REGEX REPLACE "^[^=]*=" "" file "${pair}")
  list(APPEND asset_files "${file}")
endforeach()
set(assets_cpp "${CMAKE_CURRENT_BINARY_DIR}/assets_data.cpp")
string(REPLACE ";" "|" assets_arg "${asset_pairs}")
add_custom_command(
  OUTPUT "${assets_cpp}"
  COMMAND ${CMAKE_COMMAND} "-DOUT=${assets_cpp}" "-DFILES=${assets_arg}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/assets_gen.cmake"
  DEPENDS ${asset_files} "${CMAKE_CURRENT_SOURCE_DIR}/assets_gen.cmake"
  COMMENT "Embedding the editor page"
  VERBATIM)
# .incbin reads the files when the source is assembled: rebuild it whenever one changes.
set_source_files_properties("${assets_cpp}" PROPERTIES OBJECT_DEPENDS "${asset_files}")

file(GLOB editor_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(speaku2_editor ${editor_sources} "${assets_cpp}")
add_library(speaku2::editor ALIAS speaku2_editor)
target_include_directories(speaku2_editor PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                          PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(speaku2_editor PUBLIC speaku2_pipeline PRIVATE ${CMAKE_DL_LIBS}
                      nlohmann_json::nlohmann_json speaku2_warnings)

# The HTTP transport over cpp-httplib, a module loaded by `speaku2 edit` alone (dlopen): Debian
# builds libcpp-httplib with OpenSSL, zlib and brotli, whose loading cost every other command
# 4.7 ms and ~250 page faults per process. It is written next to the speaku2 executable and
# installed in lib/speaku2/, the two places the editor looks first (src/server.cpp).
add_library(speaku2_http MODULE http/httplib_transport.cpp)
target_include_directories(speaku2_http PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(speaku2_http PRIVATE PkgConfig::HTTPLIB speaku2_warnings)
set_target_properties(speaku2_http PROPERTIES PREFIX "lib" OUTPUT_NAME "speaku2_http"
                      LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/apps"
                      CXX_VISIBILITY_PRESET hidden)
install(TARGETS speaku2_http LIBRARY DESTINATION lib/speaku2)
add_dependencies(speaku2_editor speaku2_http)
target_compile_definitions(speaku2_editor PRIVATE
                           SPEAKU2_HTTP_MODULE_BUILD_PATH="$<TARGET_FILE:speaku2_http>")
