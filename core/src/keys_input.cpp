// Reading NAME.keys.json (what formatKeysJson() writes) back into an Animation.
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keys_json.hpp"
#include "speaku2/core/timing.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

// nlohmann's ordered_json keeps the targets in the file's (the schema's) order.
using json = nlohmann::ordered_json;

constexpr std::string_view kKeysFormatName = "speaku2.keys";
constexpr int kKeysVersion = 1;

/// Errors as "keys: SOURCE: PATH: what".
struct KeysReader {
  std::string_view source;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError("keys: " + std::string(source) + ": " + path + ": " + what);
  }
  const json& member(const json& object, const std::string& path, const char* name) const {
    if (!object.contains(name)) fail(path, std::string("no \"") + name + "\"; is this a speaku2 .keys.json file?");
    return object[name];
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, found " + v.dump());
    return v.get<std::string>();
  }
  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number, found " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "expected a finite number, found " + v.dump());
    return x;
  }
};

std::string num(double x) { return detail::formatDecimal(x, 0); }

/// One target's key list: [[frame, value] or [frame, value, inSlope, outSlope], ...].
std::vector<Key> readKeys(const KeysReader& r, const json& list, const std::string& path) {
  if (!list.is_array()) r.fail(path, "expected an array of keys [frame, value], found " + list.dump());
  std::vector<Key> keys;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    const json& k = list[i];
    if (!k.is_array() || (k.size() != 2 && k.size() != 4)) {
      r.fail(at, "expected [frame, value] or [frame, value, inSlope, outSlope], found " + k.dump());
    }
    Key key;
    key.frame = r.number(k[0], at + "[0]");
    key.value = r.number(k[1], at + "[1]");
    if (key.value < 0.0 || key.value > 1.0) {
      r.fail(at, "value " + num(key.value) + " at frame " + num(key.frame) +
                     " is outside [0, 1]; a blendshape weight is between 0 and 1");
    }
    if (k.size() == 4) {
      key.smooth = true;
      key.inSlope = r.number(k[2], at + "[2]");
      key.outSlope = r.number(k[3], at + "[3]");
    }
    if (!keys.empty() && !(key.frame > keys.back().frame)) {
      r.fail(at, "frame " + num(key.frame) + " is not after the previous key's frame " +
                     num(keys.back().frame) + "; a target's keys must be in frame order, one per frame");
    }
    keys.push_back(key);
  }
  return keys;
}

}  // namespace

Animation parseKeysJson(std::string_view text, std::string_view sourceName) {
  const KeysReader r{sourceName};
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError("keys: " + std::string(sourceName) + ": line " +
                     std::to_string(detail::lineOfOffset(text, e.byte > 0 ? e.byte - 1 : 0)) +
                     ": not valid JSON: " + e.what());
  } catch (const json::exception& e) {  // a number too large for a double (1e400)
    throw InputError("keys: " + std::string(sourceName) + ": not a keys file JSON can hold: " + e.what());
  }
  if (!doc.is_object()) r.fail("(top level)", "expected an object with \"format\": \"speaku2.keys\"");
  const std::string format = r.string(r.member(doc, "(top level)", "format"), "format");
  if (format != kKeysFormatName) {
    r.fail("format", "expected \"" + std::string(kKeysFormatName) + "\", found \"" + format +
                         "\"; give the NAME.keys.json that sync or keys wrote");
  }
  const json& version = r.member(doc, "(top level)", "version");
  if (!version.is_number_integer() || version.get<long long>() != kKeysVersion) {
    r.fail("version", "unsupported version " + version.dump() + "; this program reads version " +
                          std::to_string(kKeysVersion));
  }
  Animation anim;
  anim.fps = r.number(r.member(doc, "(top level)", "fps"), "fps");
  if (!(anim.fps >= kMinFps && anim.fps <= kMaxFps)) {
    r.fail("fps", num(anim.fps) + " frames per second is outside [" + num(kMinFps) + ", " + num(kMaxFps) + "]");
  }
  anim.blendshapeNode = r.string(r.member(doc, "(top level)", "blendshape"), "blendshape");
  anim.schema = r.string(r.member(doc, "(top level)", "schema"), "schema");
  anim.strategy = r.string(r.member(doc, "(top level)", "strategy"), "strategy");
  const json& frames = r.member(doc, "(top level)", "frames");
  if (!frames.is_array() || frames.size() != 2) r.fail("frames", "expected [first, last], found " + frames.dump());
  anim.firstFrame = r.number(frames[0], "frames[0]");
  anim.lastFrame = r.number(frames[1], "frames[1]");
  if (anim.lastFrame < anim.firstFrame) {
    r.fail("frames", "last frame " + num(anim.lastFrame) + " is before first frame " + num(anim.firstFrame));
  }

  const json& targets = r.member(doc, "(top level)", "targets");
  const json& groups = r.member(doc, "(top level)", "groups");
  if (!targets.is_object()) r.fail("targets", "expected an object of target: [keys]");
  if (!groups.is_object()) r.fail("groups", "expected an object of target: group");
  // One object of tracks ("targets" or "expressions"): each name's keys, inside "frames", with
  // the group or expression target `kinds` gives it.
  auto readTracks = [&](const json& object, const std::string& objectName, const json& kinds,
                        const std::string& kindsName, const std::string& missing, std::vector<Track>& out) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      const std::string path = objectName + "." + it.key();
      Track track;
      track.target = it.key();
      if (!kinds.contains(it.key())) r.fail(kindsName, missing + " '" + it.key() + "'");
      track.group = r.string(kinds[it.key()], kindsName + "." + it.key());
      track.keys = readKeys(r, it.value(), path);
      for (std::size_t i = 0; i < track.keys.size(); ++i) {
        const double f = track.keys[i].frame;
        if (f < anim.firstFrame || f > anim.lastFrame) {
          r.fail(path + "[" + std::to_string(i) + "]", "frame " + num(f) + " is outside \"frames\" [" +
                                                           num(anim.firstFrame) + ", " + num(anim.lastFrame) + "]");
        }
      }
      out.push_back(std::move(track));
    }
  };
  readTracks(targets, "targets", groups, "groups", "no group for target", anim.tracks);
  for (auto it = groups.begin(); it != groups.end(); ++it) {
    if (!targets.contains(it.key())) r.fail("groups." + it.key(), "names target '" + it.key() + "', which \"targets\" has not");
  }
  // The expression layer's tracks (docs/emotions.md), when the file has them.
  if (doc.contains("expression_blendshape")) anim.expressionNode = r.string(doc["expression_blendshape"], "expression_blendshape");
  if (doc.contains("expressions")) {
    const json& expressions = doc["expressions"];
    const json& kinds = r.member(doc, "(top level)", "expression_targets");
    if (!expressions.is_object()) r.fail("expressions", "expected an object of target: [keys]");
    if (!kinds.is_object()) r.fail("expression_targets", "expected an object of target: expression target");
    readTracks(expressions, "expressions", kinds, "expression_targets", "no expression target for",
               anim.expressionTracks);
  }
  return anim;
}

Animation readKeysFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError("keys: " + path.string() + " not found; give the NAME.keys.json that sync or keys wrote");
  }
  return parseKeysJson(readTextFile(path, "keys", "it is not a keys file written by speaku2"), path.string());
}

}  // namespace speaku2::core
