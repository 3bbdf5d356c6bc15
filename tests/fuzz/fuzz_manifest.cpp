// Batch manifests (audio <TAB> script [<TAB> name] [<TAB> key=value ...]), read as `batch
// MANIFEST` reads them. The manifest is placed in test_audio/, so the seeds' file names exist
// and both the found-file and the missing-file paths run; parseManifest only looks at files
// (exists, is a folder), it reads none.
#include "fuzz_common.hpp"
#include "speaku2/pipeline/batch.hpp"

SPEAKU2_FUZZ_TARGET({
  static const std::filesystem::path manifest = std::filesystem::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "fuzz.tsv";
  (void)speaku2::pipeline::parseManifest(input, manifest);
})
