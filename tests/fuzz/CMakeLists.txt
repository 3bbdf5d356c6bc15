# libFuzzer harnesses for the parsers (SPEAKU2_FUZZ=ON, clang only; bench/fuzz.sh runs them).
# Each links the library it exercises, built with the same -fsanitize flags (speaku2_warnings).
foreach(pair IN ITEMS chart=speaku2::core textgrid=speaku2::formats lexicon=speaku2::core
                      schema=speaku2::core calibration=speaku2::core glb=speaku2::formats
                      wav=speaku2::audio manifest=speaku2::pipeline rules=speaku2::core
                      corrections=speaku2::pipeline script=speaku2::core)
  string(REPLACE "=" ";" parts "${pair}")
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib} speaku2_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE SPEAKU2_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
