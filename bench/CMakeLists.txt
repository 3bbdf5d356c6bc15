# Benchmarks and measurements: programs that print figures reported in docs/ (not CTest tests).
# Build one with `cmake --build <dir> --target <name>`; they are not part of `all`.

# G2P accuracy against CMUdict, overall and on the most frequent words (docs/g2p.md).
# Needs sphinxbase only to read the language model that ranks words by frequency.
add_executable(g2p_accuracy EXCLUDE_FROM_ALL g2p_accuracy.cpp)
target_link_libraries(g2p_accuracy PRIVATE speaku2::core speaku2_pocketsphinx CLI11::CLI11
                      speaku2_warnings)

# Audio front end speed: loadAudio + analyze on a generated recording, medians (docs/accuracy.md).
add_executable(audio_load EXCLUDE_FROM_ALL audio_load.cpp)
target_link_libraries(audio_load PRIVATE speaku2::audio PkgConfig::SNDFILE CLI11::CLI11 speaku2_warnings)
