#pragma once
// Viseme schemas (groups of phonemes that share a mouth shape) and the maps from a schema's
// groups to a rig's blendshape targets. Both are data files (core/data/schemas/, a map file per
// rig); the thesis' 10- and 16-group schemas are §4.1.1's $su2Phonemes and $su2Phonemes2.
//
// (Owner: core keyframe work. Shared with exporters and the demo head; extend, do not break.)

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

struct VisemeGroup {
  std::string name;               ///< group name as the schema file gives it ("MBP", "sil", "A")
  std::vector<Phoneme> phonemes;  ///< phonemes this mouth shape covers
};

struct VisemeSchema {
  std::string name;                 ///< "ten", "sixteen", "preston-blair", "mpeg4", or file stem
  std::vector<VisemeGroup> groups;  ///< in schema order (the order maps are written in)
  int restGroup = -1;               ///< group used for rest/silence, -1 if the schema has none

  /// Index of the group that covers `ph`. Throws InvalidArgument if the schema leaves it out.
  int groupOf(Phoneme ph) const;
};

/// A built-in schema by name or alias ("10", "ten", "16", "sixteen", "preston-blair", "rhubarb",
/// "mpeg4", "meta"), or a schema file path. Throws InvalidArgument for an unknown name (listing
/// the built-in ones) and InputError naming file and line for a malformed file.
VisemeSchema loadSchema(std::string_view nameOrPath);

/// Names of the built-in schemas, as accepted by loadSchema().
std::vector<std::string> builtinSchemaNames();

/// One blendshape target name per schema group, in group order (thesis map10.txt/map16.txt).
struct TargetMap {
  std::vector<std::string> targets;
};

/// Targets named after the schema's groups.
TargetMap defaultTargetMap(const VisemeSchema& schema);

/// Reads a map file for `schema`. Throws InputError naming file and line when a group is
/// unmapped, a target is named twice, or the group count is wrong.
TargetMap loadTargetMap(const std::filesystem::path& path, const VisemeSchema& schema);

}  // namespace speaku2::core
