#pragma once
// glTF 2.0 binary (.glb) export: the demo head, or a user's .glb with morph targets, with the
// morph-weight animation (one channel on the mesh node's "weights": LINEAR for linear keys,
// CUBICSPLINE with the keys' tangents when any track has smooth keys).

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "speaku2/core/animation.hpp"
#include "speaku2/formats/demo_head.hpp"
#include "speaku2/formats/format.hpp"

namespace speaku2::formats {

/// The two chunks of a .glb.
struct Glb {
  nlohmann::json json;
  std::string bin;  ///< the BIN chunk's bytes (empty if the file has none)
};

/// Splits a .glb. Throws InputError naming `sourceName` for a bad magic, version, length or
/// chunk layout, or JSON that does not parse.
Glb parseGlb(std::string_view bytes, std::string_view sourceName);

/// Joins JSON and BIN into .glb bytes (chunks padded to 4 bytes as the spec requires).
std::string serializeGlb(const Glb& glb);

/// The head as a glTF asset with `animation` on its morph weights. A target of the head that no
/// track drives stays at 0; a track whose target the head lacks is ignored (the caller builds
/// the head from the tracks, see formatGlb). `audioUri` ("" = none) is referenced from
/// asset.extras.audio for viewers.
Glb demoHeadGlb(const HeadMesh& head, const core::Animation& animation,
                const std::string& audioUri);

/// Adds `animation` to a user's glb: the first mesh with morph targets and
/// mesh.extras.targetNames is animated through its node; tracks are matched to target names.
/// Throws InputError naming the file when no such mesh or node exists, when a track's target is
/// not among the mesh's targetNames (listing them), or when buffer 0 is not the GLB's BIN chunk.
Glb animateUserGlb(Glb glb, const core::Animation& animation, const std::string& audioUri,
                   std::string_view sourceName);

/// Checks, before any work, that `rig` is a .glb animateUserGlb() can animate with `targets`
/// (a map's targets): one file with a mesh whose targetNames include every one. Throws
/// InputError starting with `what` ("sync: --rig face.glb") for a file that does not read or
/// parse, and for what animateUserGlb() refuses, listing the rig's target names.
void checkRigGlb(const std::filesystem::path& rig, const std::vector<std::string>& targets,
                 std::string_view what);

/// The glb format's writer: context.rigGlb if given, else the demo head with one morph target
/// per animation track (posed from the track's schema group; the 16-group head by default).
std::string formatGlb(const ExportContext& context);

/// The morph target names the glb format animates for `context`: the --rig's targetNames, or
/// the demo head's. Expression tracks (Animation::expressionTracks) whose target is not among
/// them are left out of the glb; the caller tells the user which. Throws what formatGlb throws
/// for a rig that does not read.
std::vector<std::string> glbTargetNames(const ExportContext& context);

}  // namespace speaku2::formats
