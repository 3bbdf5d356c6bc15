# speaku2::align — energy/onset segmenter, snapping script words, acoustic aligner (PocketSphinx).
file(GLOB align_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
if(NOT align_sources)  # until the module's first source lands
  set(align_sources "${PROJECT_SOURCE_DIR}/cmake/empty.cpp")
endif()
add_library(speaku2_align ${align_sources})
add_library(speaku2::align ALIAS speaku2_align)
target_include_directories(speaku2_align PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(speaku2_align PUBLIC speaku2::core speaku2::audio
                      PRIVATE speaku2_pocketsphinx Eigen3::Eigen speaku2_warnings)
target_compile_definitions(speaku2_align PUBLIC
  SPEAKU2_DEFAULT_PS_MODEL="/usr/share/pocketsphinx/model/en-us/en-us")
# The senone table's Gaussian sums must be PocketSphinx's single-precision operations in its
# order (SenoneScorer; the AVX2 and portable kernels give the same table): no multiply-add
# fusion, even in a build for a processor with FMA (-march=native).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/senone_scorer.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
  # The same for the energy aligner's programme: its AVX2 and portable loops give the same bits.
  set_source_files_properties(src/frame_scores.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-O3")
endif()
