// speaku2 schemas: list the built-in viseme schemas, or print one schema's groups.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "speaku2/core/viseme_schema.hpp"

namespace speaku2::apps {
namespace {

std::string groupLine(const core::VisemeGroup& g, bool rest) {
  std::string phonemes;
  for (const auto ph : g.phonemes) {
    phonemes += (phonemes.empty() ? "" : " ") + std::string(core::symbol(ph));
  }
  return g.name + "\t" + (rest ? std::string("(rest)") : phonemes) + "\t" + g.note + "\n";
}

void runSchemas(const std::string& name) {
  std::string out;
  if (name.empty()) {
    for (const auto& n : core::builtinSchemaNames()) {
      const auto schema = core::loadSchema(n);
      out += n + "\t" + std::to_string(schema.groups.size()) + " groups\t";
      for (std::size_t g = 0; g < schema.groups.size(); ++g) {
        out += (g ? " " : "") + schema.groups[g].name;
      }
      out += "\n";
    }
  } else {
    const auto schema = core::loadSchema(name);
    for (std::size_t g = 0; g < schema.groups.size(); ++g) {
      out += groupLine(schema.groups[g], static_cast<int>(g) == schema.restGroup);
    }
  }
  std::cout << out;
}

}  // namespace

SPEAKU2_COMMAND(35, [](CLI::App& app) {
  auto name = std::make_shared<std::string>();
  auto* sub = app.add_subcommand(
      "schemas",
      "Without an argument: list the built-in viseme schemas (NAME<TAB>N groups<TAB>GROUPS). "
      "With a schema name or file: print its groups, GROUP<TAB>PHONEMES<TAB>NOTE, in the order "
      "a target map lists them.");
  sub->add_option("schema", *name,
                  "Schema name (10, 16, preston-blair, mpeg4, or an alias) or schema file; "
                  "default: list all");
  sub->callback([name] { runSchemas(*name); });
});

}  // namespace speaku2::apps
