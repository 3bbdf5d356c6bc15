# One GoogleTest executable per library; the tree mirrors the source tree.
# Test data is read in place: SPEAKU2_SOURCE_DIR points at the checkout.
function(speaku2_add_test_suite name lib dir)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp")
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main GTest::gmock speaku2_warnings)
  target_compile_definitions(${name} PRIVATE SPEAKU2_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # Only the CLI tests run the built speaku2: the others build without it (the sanitizer run of
  # core, audio and formats tests in scripts/setup.sh builds none of align, apps or the editor).
  if(dir STREQUAL "apps")
    target_compile_definitions(${name} PRIVATE SPEAKU2_BINARY="$<TARGET_FILE:speaku2>")
    add_dependencies(${name} speaku2)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
endfunction()

speaku2_add_test_suite(core_tests speaku2::core core)
speaku2_add_test_suite(audio_tests speaku2::audio audio)
# The audio tests write their fixtures (every PCM width, float, FLAC, OGG) with libsndfile itself.
if(TARGET audio_tests)
  target_link_libraries(audio_tests PRIVATE PkgConfig::SNDFILE)
endif()
speaku2_add_test_suite(align_tests speaku2::align align)
# White-box tests of the aligner's private pieces (model reader, phone Viterbi) include align/src.
if(TARGET align_tests)
  target_include_directories(align_tests PRIVATE "${PROJECT_SOURCE_DIR}/align/src")
endif()
speaku2_add_test_suite(formats_tests speaku2::formats formats)
# CLI end-to-end tests run the built binary (SPEAKU2_BINARY) on bundled data.
speaku2_add_test_suite(apps_tests speaku2::pipeline apps)
# The editor's server API, through a real HTTP client (cpp-httplib's).
speaku2_add_test_suite(editor_tests speaku2::editor editor)
if(TARGET editor_tests)
  target_link_libraries(editor_tests PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
endif()
# The CLI tests name the binary's exit codes (apps/exit_codes.hpp).
if(TARGET apps_tests)
  target_include_directories(apps_tests PRIVATE "${PROJECT_SOURCE_DIR}/apps")
endif()

# Tests that drive real client programs (Blender, Praat, gltf-validator) live in tests/clients/
# as shell scripts, registered here when present.
file(GLOB client_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/clients/*_test.sh")
foreach(script IN LISTS client_tests)
  get_filename_component(tname "${script}" NAME_WE)
  add_test(NAME clients.${tname} COMMAND bash "${script}" "$<TARGET_FILE:speaku2>"
           WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
  set_tests_properties(clients.${tname} PROPERTIES LABELS clients)
endforeach()

# STYLE.md's "functions fit on a screen or two": no function in align/, apps/pipeline/ or core/
# over 150 lines unless the comment above it says why (tools/function_lengths.py; a second).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME conventions.function_lengths
           COMMAND Python3::Interpreter "${PROJECT_SOURCE_DIR}/tools/function_lengths.py")
  set_tests_properties(conventions.function_lengths PROPERTIES LABELS conventions)
endif()
