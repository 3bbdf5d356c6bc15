# speaku2::audio — reading audio (libsndfile), resampling (libsoxr), spectral features (KissFFT).
file(GLOB audio_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
if(NOT audio_sources)  # until the module's first source lands
  set(audio_sources "${PROJECT_SOURCE_DIR}/cmake/empty.cpp")
endif()
add_library(speaku2_audio ${audio_sources})
add_library(speaku2::audio ALIAS speaku2_audio)
target_include_directories(speaku2_audio PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(speaku2_audio PUBLIC speaku2::core
                      PRIVATE PkgConfig::SNDFILE PkgConfig::SOXR kissfft::kissfft Eigen3::Eigen
                              speaku2_warnings)
