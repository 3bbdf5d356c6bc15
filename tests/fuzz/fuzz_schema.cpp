// Viseme schema files, group -> target map files (against a parsed schema and the built-in
// one) and expression map files (--expression-map).
#include "fuzz_common.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/viseme_schema.hpp"

SPEAKU2_FUZZ_TARGET({
  try {
    const auto schema = speaku2::core::parseSchema(input, "fuzz", "fuzz");
    (void)speaku2::core::parseTargetMap(input, schema, "fuzz");
  } catch (const speaku2::Error&) {
  }
  try {
    (void)speaku2::core::parseExpressionMap(input, "fuzz");
  } catch (const speaku2::Error&) {
  }
  static const auto builtin = speaku2::core::loadSchema("16");
  (void)speaku2::core::parseTargetMap(input, builtin, "fuzz");
})
