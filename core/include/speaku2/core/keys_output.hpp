#pragma once
// Writers for an Animation: its keys as JSON (read back by keys_json.hpp) and as the Maya MEL
// script the 2002 plug-in effectively executed, with the Maya naming rules both share.

#include <string>
#include <string_view>

#include "speaku2/core/animation.hpp"

namespace speaku2::core {

/// Keys as JSON: {"format":"speaku2.keys","version":1,"fps":…,"blendshape":…,"schema":…,
/// "strategy":…,"frames":[first,last],"targets":{"name":[[frame,value],…]},
/// "groups":{"name":"group"}}; targets in schema group order, whole frames as integers. A
/// smooth key (Key::smooth) is [frame, value, inSlope, outSlope], slopes in weight per frame.
std::string formatKeysJson(const Animation& animation);

/// A Maya MEL script that keys the blendShape node's targets with setKeyframe, as the 2002
/// plug-in executed it: it stops with a clear error when the node or a target is missing, sets
/// the scene's time unit for the fps (mayaTimeUnit) and keys linear keys with linear tangents,
/// smooth keys with fixed tangents of their slopes (docs/formats.md).
/// Throws InvalidArgument for an fps Maya has no time unit for or an invalid node name.
std::string formatMel(const Animation& animation);

/// Whether `name` can be a Maya node (the --blendshape node the MEL script and .anim file key):
/// letters, digits and '_', not starting with a digit, in ':' namespaces and '|' DAG paths
/// whose every part is such a name ("face_GEO|visemes", "char1:visemes"; not "1node").
bool isValidMayaNodeName(std::string_view name);

/// The message for a --blendshape `name` that isValidMayaNodeName() refuses, what to do included
/// (`option` is what the user gives the name with: "--blendshape", a manifest's "blendshape=").
std::string invalidMayaNodeNameMessage(std::string_view name, std::string_view option = "--blendshape");

/// Maya's `currentUnit -time` name for `fps`: 24 film, 25 pal, 30 ntsc, 48 show, 50 palf,
/// 60 ntscf, 15 game, 29.97 "29.97fps" (also 23.976, 47.952, 59.94 and Maya's other whole
/// rates as "<N>fps"). Empty if Maya has none.
std::string mayaTimeUnit(double fps);

/// "Maya has no time unit for 27 fps; use 24, 25, ...": why a Maya format cannot be written at
/// `fps` (mayaTimeUnit() empty), what to do included.
std::string noMayaTimeUnitMessage(double fps);

}  // namespace speaku2::core
