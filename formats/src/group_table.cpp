#include "speaku2/formats/group_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::formats {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string joined(const std::vector<std::string>& names) { return core::joined(names, ", "); }

}  // namespace

ParamTable parseParamTable(std::string_view text, std::string_view sourceName,
                           const std::vector<std::string>& allowedNames, double minValue,
                           double maxValue) {
  ParamTable table;
  int lineNo = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = (nl == std::string_view::npos) ? text.size() + 1 : nl + 1;
    ++lineNo;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = "formats: " + std::string(sourceName) + ": line " + std::to_string(lineNo);
    const size_t tab = line.find('\t');
    const std::string key(trim(line.substr(0, tab)));
    if (key.empty()) throw InputError(where + ": empty key");
    if (std::find(table.keys.begin(), table.keys.end(), key) != table.keys.end()) {
      throw InputError(where + ": '" + key + "' is listed twice");
    }
    ParamRow row;
    if (tab != std::string_view::npos) {
      std::istringstream pairs{std::string(line.substr(tab + 1))};
      std::string pair;
      while (pairs >> pair) {
        const size_t eq = pair.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == pair.size()) {
          throw InputError(where + ": '" + pair + "' is not name=value");
        }
        const std::string name = pair.substr(0, eq);
        const std::string valueText = pair.substr(eq + 1);
        if (!allowedNames.empty() &&
            std::find(allowedNames.begin(), allowedNames.end(), name) == allowedNames.end()) {
          throw InputError(where + ": unknown parameter '" + name + "'; valid: " + joined(allowedNames));
        }
        double value = 0.0;
        const auto [end, ec] = std::from_chars(valueText.data(), valueText.data() + valueText.size(), value);
        if (ec != std::errc() || end != valueText.data() + valueText.size() || !std::isfinite(value)) {
          throw InputError(where + ": value '" + valueText + "' of " + name + " is not a number");
        }
        if (value < minValue || value > maxValue) {
          throw InputError(where + ": value " + valueText + " of " + name + " is outside [" +
                           std::to_string(minValue) + ", " + std::to_string(maxValue) + "]");
        }
        if (row.count(name) != 0) throw InputError(where + ": " + name + " given twice");
        row[name] = value;
      }
    }
    table.keys.push_back(key);
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::vector<ParamRow> groupParams(std::string_view dir, const core::VisemeSchema& schema,
                                  const std::vector<std::string>& allowedNames, double minValue,
                                  double maxValue) {
  const std::string schemaFile = std::string(dir) + "/" + schema.name + ".tsv";
  std::vector<ParamRow> out;
  if (const auto text = core::embeddedData(schemaFile)) {
    const ParamTable table = parseParamTable(*text, schemaFile, allowedNames, minValue, maxValue);
    for (const auto& group : schema.groups) {
      const auto it = std::find(table.keys.begin(), table.keys.end(), group.name);
      if (it == table.keys.end()) {
        throw InputError("formats: " + schemaFile + ": no row for group '" + group.name +
                         "' of schema " + schema.name + "; add a line '" + group.name + "<TAB>...'");
      }
      out.push_back(table.rows[static_cast<size_t>(it - table.keys.begin())]);
    }
    return out;
  }
  const std::string phonemeFile = std::string(dir) + "/phonemes.tsv";
  const auto text = core::embeddedData(phonemeFile);
  if (!text) throw InputError("formats: embedded data " + phonemeFile + " is missing (broken build?)");
  const ParamTable table = parseParamTable(*text, phonemeFile, allowedNames, minValue, maxValue);
  for (const auto& key : table.keys) {
    if (!core::phonemeFromSymbol(key)) {
      throw InputError("formats: " + phonemeFile + ": '" + key + "' is not an NRL phoneme symbol");
    }
  }
  for (const auto& group : schema.groups) {
    ParamRow mean;
    for (const core::Phoneme ph : group.phonemes) {
      const auto it = std::find_if(table.keys.begin(), table.keys.end(), [&](const std::string& k) {
        return core::phonemeFromSymbol(k) == ph;
      });
      if (it == table.keys.end()) {
        throw InputError("formats: " + phonemeFile + ": no row for phoneme " +
                         std::string(core::symbol(ph)));
      }
      for (const auto& [name, value] : table.rows[static_cast<size_t>(it - table.keys.begin())]) {
        mean[name] += value / static_cast<double>(group.phonemes.size());
      }
    }
    out.push_back(std::move(mean));
  }
  return out;
}

}  // namespace speaku2::formats
