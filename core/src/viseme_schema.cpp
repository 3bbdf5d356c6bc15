#include "speaku2/core/viseme_schema.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

constexpr std::string_view kRestMarker = "(rest)";
constexpr std::string_view kSchemaDir = "schemas/";
constexpr std::string_view kSchemaExt = ".tsv";

/// Built-in aliases: the thesis' own numbers, Rhubarb's and Meta's names.
const std::map<std::string, std::string, std::less<>>& aliases() {
  static const std::map<std::string, std::string, std::less<>> kAliases = {
      {"10", "ten"}, {"16", "sixteen"}, {"rhubarb", "preston-blair"}, {"meta", "mpeg4"},
      {"oculus", "mpeg4"}};
  return kAliases;
}

std::string where(std::string_view source, std::size_t line) {
  return std::string(source) + ": line " + std::to_string(line) + ": ";
}

bool isCommentOrBlank(std::string_view line) {
  const std::string_view t = detail::trim(line);
  return t.empty() || t.front() == '#';
}

std::string joinNames(const std::vector<std::string>& names) { return joined(names, ", "); }

}  // namespace

bool isValidTargetName(std::string_view name) {
  if (name.empty()) return false;
  const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  if (!alpha(name.front())) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

int VisemeSchema::groupOf(Phoneme ph) const {
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& phs = groups[g].phonemes;
    if (std::find(phs.begin(), phs.end(), ph) != phs.end()) return static_cast<int>(g);
  }
  throw InvalidArgument("schema: " + name + ": no group covers phoneme " +
                        std::string(symbol(ph)));
}

VisemeSchema parseSchema(std::string_view text, std::string_view name,
                         std::string_view sourceName) {
  if (const auto bad = detail::firstInvalidUtf8(text)) {
    throw InputError("schema: " + where(sourceName, detail::lineOfOffset(text, *bad)) +
                     "text is not UTF-8 (byte " + std::to_string(*bad) + "); save it as UTF-8");
  }
  VisemeSchema schema;
  schema.name = std::string(name);
  std::map<Phoneme, std::pair<std::size_t, std::string>> ownerOf;  // phoneme -> (line, group)
  std::set<std::string, std::less<>> groupNames;
  for (const auto& line : detail::splitLines(text)) {
    if (isCommentOrBlank(line.text)) continue;
    const auto fields = detail::splitFields(line.text, '\t');
    if (fields.size() < 2 || fields.size() > 3) {
      throw InputError("schema: " + where(sourceName, line.number) + "expected 2 or 3 tab-separated "
                       "columns (group, phonemes, note), found " + std::to_string(fields.size()) +
                       " in '" + std::string(line.text) + "'");
    }
    VisemeGroup group;
    group.name = std::string(detail::trim(fields[0]));
    if (!isValidTargetName(group.name)) {
      throw InputError("schema: " + where(sourceName, line.number) + "group name '" + group.name +
                       "' is not a valid target name (letters, digits, '_', not starting with a digit)");
    }
    if (!groupNames.insert(group.name).second) {
      throw InputError("schema: " + where(sourceName, line.number) + "group '" + group.name +
                       "' is defined twice");
    }
    if (fields.size() == 3) group.note = std::string(detail::trim(fields[2]));
    const std::string_view phonemeList = detail::trim(fields[1]);
    if (phonemeList == kRestMarker) {
      if (schema.restGroup >= 0) {
        throw InputError("schema: " + where(sourceName, line.number) + "second rest group '" +
                         group.name + "' (already '" + schema.groups[static_cast<std::size_t>(schema.restGroup)].name +
                         "'); a schema has at most one");
      }
      schema.restGroup = static_cast<int>(schema.groups.size());
    } else {
      for (const auto raw : detail::splitFields(phonemeList, ',')) {
        const std::string_view sym = detail::trim(raw);
        const auto ph = phonemeFromSymbol(sym);
        if (!ph) {
          throw InputError("schema: " + where(sourceName, line.number) + "unknown phoneme '" +
                           std::string(sym) + "' in group '" + group.name +
                           "' (NRL symbols as in docs/keyframes.md, e.g. IY, p, HH, NG)");
        }
        const auto [it, inserted] = ownerOf.emplace(*ph, std::make_pair(line.number, group.name));
        if (!inserted) {
          if (it->second.second == group.name) continue;  // "h,HH": one phoneme listed twice
          throw InputError("schema: " + where(sourceName, line.number) + "phoneme " +
                           std::string(symbol(*ph)) + " in group '" + group.name +
                           "' is already in group '" + it->second.second + "' (line " +
                           std::to_string(it->second.first) + ")");
        }
        group.phonemes.push_back(*ph);
      }
      if (group.phonemes.empty()) {
        throw InputError("schema: " + where(sourceName, line.number) + "group '" + group.name +
                         "' lists no phonemes (write (rest) for a rest group)");
      }
    }
    schema.groups.push_back(std::move(group));
  }
  if (schema.groups.empty()) {
    throw InputError("schema: " + std::string(sourceName) + ": no groups found");
  }
  std::vector<std::string> missing;
  for (const Phoneme ph : allPhonemes()) {
    if (!ownerOf.count(ph)) missing.emplace_back(symbol(ph));
  }
  if (!missing.empty()) {
    throw InputError("schema: " + std::string(sourceName) + ": no group covers " +
                     joinNames(missing) + "; every one of the " + std::to_string(kPhonemeCount) +
                     " phonemes needs a group");
  }
  return schema;
}

std::vector<std::string> builtinMapNames() {
  constexpr std::string_view kMapDir = "maps/";
  std::vector<std::string> names;
  for (const auto& path : embeddedDataList(kMapDir)) {
    std::string_view n(path);
    n.remove_prefix(kMapDir.size());
    if (n.size() > kSchemaExt.size() && n.substr(n.size() - kSchemaExt.size()) == kSchemaExt) {
      n.remove_suffix(kSchemaExt.size());
      names.emplace_back(n);
    }
  }
  return names;
}

std::vector<std::string> builtinSchemaNames() {
  std::vector<std::string> names;
  for (const auto& path : embeddedDataList(kSchemaDir)) {
    std::string_view n(path);
    n.remove_prefix(kSchemaDir.size());
    if (n.size() > kSchemaExt.size() && n.substr(n.size() - kSchemaExt.size()) == kSchemaExt) {
      n.remove_suffix(kSchemaExt.size());
      names.emplace_back(n);
    }
  }
  return names;
}

VisemeSchema loadSchema(std::string_view nameOrPath) {
  std::string name(nameOrPath);
  if (const auto it = aliases().find(name); it != aliases().end()) name = it->second;
  const std::string embeddedPath = std::string(kSchemaDir) + name + std::string(kSchemaExt);
  if (const auto content = embeddedData(embeddedPath)) {
    return parseSchema(*content, name, embeddedPath);
  }
  const std::filesystem::path path(nameOrPath);
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) {
    return parseSchema(readTextFile(path), path.stem().string(), path.string());
  }
  // A value that looks like a path is a file that is missing (bad input), not an unknown name
  // (bad command line).
  if (nameOrPath.find_first_of("/\\") != std::string_view::npos || path.has_extension() ||
      std::filesystem::is_directory(path, ec)) {
    throw InputError("schema: " + path.string() +
                     (std::filesystem::is_directory(path, ec) ? ": is a folder, not a schema file"
                                                              : ": no such file") +
                     "; check the path, or give a built-in schema (" + joinNames(builtinSchemaNames()) + ")");
  }
  throw InvalidArgument("schema: unknown schema '" + std::string(nameOrPath) +
                        "': not a built-in one (" + joinNames(builtinSchemaNames()) +
                        "; aliases 10, 16, rhubarb, meta) and no such file");
}

TargetMap defaultTargetMap(const VisemeSchema& schema) {
  TargetMap map;
  for (const auto& g : schema.groups) map.targets.push_back(g.name);
  return map;
}

TargetMap parseTargetMap(std::string_view text, const VisemeSchema& schema,
                         std::string_view sourceName) {
  if (const auto bad = detail::firstInvalidUtf8(text)) {
    throw InputError("map: " + where(sourceName, detail::lineOfOffset(text, *bad)) +
                     "text is not UTF-8 (byte " + std::to_string(*bad) + "); save it as UTF-8");
  }
  const std::size_t groupCount = schema.groups.size();
  std::vector<std::string> targets(groupCount);
  std::vector<std::size_t> mappedOnLine(groupCount, 0);
  std::map<std::string, std::size_t, std::less<>> targetLine;
  enum class Form { Unknown, Named, Positional } form = Form::Unknown;
  std::size_t positional = 0;
  std::size_t lastLine = 0;
  for (const auto& line : detail::splitLines(text)) {
    if (isCommentOrBlank(line.text)) continue;
    lastLine = line.number;
    const auto fields = detail::splitFields(line.text, '\t');
    if (fields.size() > 2) {
      throw InputError("map: " + where(sourceName, line.number) + "expected 'group<TAB>target' or "
                       "one target name, found " + std::to_string(fields.size()) + " columns");
    }
    const Form lineForm = fields.size() == 2 ? Form::Named : Form::Positional;
    if (form == Form::Unknown) form = lineForm;
    if (form != lineForm) {
      throw InputError("map: " + where(sourceName, line.number) + "mixes 'group<TAB>target' lines "
                       "with bare target lines; use one form for the whole file");
    }
    std::size_t group = 0;
    const std::string target(detail::trim(fields.back()));
    if (form == Form::Named) {
      const std::string_view groupName = detail::trim(fields[0]);
      const auto it = std::find_if(schema.groups.begin(), schema.groups.end(),
                                   [&](const VisemeGroup& g) { return g.name == groupName; });
      if (it == schema.groups.end()) {
        throw InputError("map: " + where(sourceName, line.number) + "unknown group '" +
                         std::string(groupName) + "' for schema " + schema.name + " (groups: " +
                         joinNames(defaultTargetMap(schema).targets) + ")");
      }
      group = static_cast<std::size_t>(it - schema.groups.begin());
      if (mappedOnLine[group] != 0) {
        throw InputError("map: " + where(sourceName, line.number) + "group '" +
                         std::string(groupName) + "' is mapped twice (also line " +
                         std::to_string(mappedOnLine[group]) + ")");
      }
    } else {
      group = positional++;
      if (group >= groupCount) {
        throw InputError("map: " + where(sourceName, line.number) + "more targets than schema " +
                         schema.name + " has groups (" + std::to_string(groupCount) + ")");
      }
    }
    if (!isValidTargetName(target)) {
      throw InputError("map: " + where(sourceName, line.number) + "target name '" + target +
                       "' is not a valid blendshape target name (letters, digits, '_')");
    }
    if (const auto [it, inserted] = targetLine.emplace(target, line.number); !inserted) {
      throw InputError("map: " + where(sourceName, line.number) + "target '" + target +
                       "' is named twice (also line " + std::to_string(it->second) +
                       "); each group needs its own target");
    }
    targets[group] = target;
    mappedOnLine[group] = line.number;
  }
  if (form == Form::Positional && positional != groupCount) {
    throw InputError("map: " + where(sourceName, lastLine) + "lists " + std::to_string(positional) +
                     " targets but schema " + schema.name + " has " + std::to_string(groupCount) +
                     " groups");
  }
  std::vector<std::string> unmapped;
  for (std::size_t g = 0; g < groupCount; ++g) {
    if (mappedOnLine[g] == 0) unmapped.push_back(schema.groups[g].name);
  }
  if (!unmapped.empty()) {
    throw InputError("map: " + std::string(sourceName) + ": group(s) " + joinNames(unmapped) +
                     " of schema " + schema.name + " not mapped to a target; add a line "
                     "'group<TAB>target' for each");
  }
  return TargetMap{std::move(targets)};
}

TargetMap loadTargetMap(const std::filesystem::path& path, const VisemeSchema& schema) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    const std::string embeddedPath = "maps/" + path.string();
    if (const auto content = embeddedData(embeddedPath)) {
      return parseTargetMap(*content, schema, embeddedPath);
    }
    const std::string withExt = embeddedPath + ".tsv";
    if (const auto content = embeddedData(withExt)) return parseTargetMap(*content, schema, withExt);
    std::vector<std::string> stems;
    for (const auto& m : embeddedDataList("maps/")) stems.push_back(std::filesystem::path(m).stem().string());
    const std::string names = joinNames(stems);
    // As for --schema: a value that looks like a path is a missing file (bad input, exit 1),
    // anything else an unknown name (bad command line, exit 2).
    const std::string text = path.string();
    const std::string message = "map " + text + ": no such file and no built-in map of that name (built-in: " +
                                names + "); give a map file (docs/rigs.md) or one of those names";
    if (text.find_first_of("/\\") != std::string::npos || path.has_extension()) throw InputError(message);
    throw InvalidArgument(message);
  }
  return parseTargetMap(readTextFile(path), schema, path.string());
}

}  // namespace speaku2::core
