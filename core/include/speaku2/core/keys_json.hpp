#pragma once
// Reading NAME.keys.json back into an Animation: the inverse of formatKeysJson()
// (keys_output.hpp), for tools that measure or convert keys made earlier (`speaku2 qc`).

#include <filesystem>
#include <string_view>

#include "speaku2/core/animation.hpp"

namespace speaku2::core {

/// Parses a keys file: {"format":"speaku2.keys","version":1,"fps":F,"blendshape":S,
/// "schema":S,"strategy":S,"frames":[first,last],"targets":{"name":[KEY,…]},
/// "groups":{"name":"group"}}. A KEY is `[frame, value]` (a linear key) or
/// `[frame, value, inSlope, outSlope]` (a smooth key, slopes in weight per frame; Key::smooth).
/// Tracks come out in the file's target order (the schema's group order when speaku2 wrote it);
/// diagnostics are not in the file and stay empty.
/// Throws InputError naming `sourceName` and the JSON path of what is wrong ("keys: a.keys.json:
/// targets.MBP[2]: frame 10 is not after the previous key's frame 10"): not JSON, not
/// "speaku2.keys", an unknown version, fps outside [kMinFps, kMaxFps], a key that is not 2 or 4
/// finite numbers, frames not increasing within a target, a value outside [0, 1], a key outside
/// "frames", a target without a group or a group without a target.
Animation parseKeysJson(std::string_view text, std::string_view sourceName);

/// Reads and parses the keys file at `path` (parseKeysJson(), errors named after the path).
/// Throws InputError for a missing or unreadable file as well.
Animation readKeysFile(const std::filesystem::path& path);

}  // namespace speaku2::core
