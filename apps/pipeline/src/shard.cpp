// Sharding and content hashing for batch runs.
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace speaku2::pipeline {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t seed) {
  // FNV-1a, 64-bit (Fowler, Noll, Vo; http://www.isthe.com/chongo/tech/comp/fnv/): the prime
  // 2^40 + 2^8 + 0xb3. Not cryptographic: it identifies inputs, it does not defend against
  // someone crafting collisions.
  constexpr std::uint64_t kPrime = 1099511628211ull;
  std::uint64_t h = seed;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= kPrime;
  }
  return h;
}

Shard parseShard(std::string_view text) {
  const std::size_t slash = text.find('/');
  Shard s;
  auto num = [&](std::string_view part, int& out) {
    const auto r = std::from_chars(part.data(), part.data() + part.size(), out);
    return r.ec == std::errc() && r.ptr == part.data() + part.size() && !part.empty();
  };
  if (slash == std::string_view::npos || !num(text.substr(0, slash), s.index) ||
      !num(text.substr(slash + 1), s.count) || s.count < 1 || s.index < 1 || s.index > s.count) {
    throw InvalidArgument("batch: --shard '" + std::string(text) +
                          "' must be K/N with 1 <= K <= N (e.g. 2/8; with a 0-based scheduler "
                          "index use $((INDEX+1))/N)");
  }
  return s;
}

bool inShard(const BatchItem& item, const Shard& shard) {
  return fnv1a64(item.name) % std::uint64_t(shard.count) == std::uint64_t(shard.index - 1);
}

std::string inputHash(const BatchItem& item, std::string_view settingsKey) {
  std::uint64_t h = fnv1a64("speaku2-batch-v1");
  std::error_code ec;
  if (std::filesystem::is_directory(item.audioPath, ec)) {
    throw InputError("batch: " + item.audioPath.string() + ": is a folder, not an audio file; give the "
                     "recording's file in the manifest's audio column");
  }
  if (std::filesystem::exists(item.audioPath, ec) && !std::filesystem::is_regular_file(item.audioPath, ec)) {
    throw InputError("batch: " + item.audioPath.string() +
                     ": is not a regular file (a pipe or a device); save the recording to a file first");
  }
  std::ifstream in(item.audioPath, std::ios::binary);
  if (!in) {
    throw InputError("batch: " + item.audioPath.string() + ": cannot open for reading: " +
                     std::strerror(errno));
  }
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv1a64(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())), h);
  }
  if (in.bad()) throw InputError("batch: " + item.audioPath.string() + ": read error");
  // A recording without a script is recognised: "\x1f" is in no script file's text.
  const std::string script = item.recognise      ? std::string("\x1frecognised")
                             : item.inlineScript ? *item.inlineScript
                                                 : core::readScriptFile(item.scriptPath.value_or(""));
  // Separators keep "ab"+"c" and "a"+"bc" apart.
  h = fnv1a64("\x1fscript\x1f", h);
  h = fnv1a64(script, h);
  for (const auto& [k, v] : item.settings) {
    h = fnv1a64("\x1f" + k + "=" + v, h);
  }
  h = fnv1a64("\x1foptions\x1f", h);
  h = fnv1a64(settingsKey, h);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string summaryStem(const Shard& shard) {
  if (shard.count == 1) return "batch-summary";
  return "batch-summary." + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
}

std::optional<Shard> shardOfSummaryName(const std::filesystem::path& summary) {
  // NAME.K-of-N.EXT: the last dot-separated part before the extension.
  const std::string part = summary.stem().extension().string();  // ".2-of-4"
  const std::size_t of = part.find("-of-");
  if (part.size() < 2 || of == std::string::npos) return std::nullopt;
  Shard s;
  auto whole = [](std::string_view digits, int& out) {
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    return !digits.empty() && r.ec == std::errc() && r.ptr == digits.data() + digits.size();
  };
  const std::string_view p(part);
  if (!whole(p.substr(1, of - 1), s.index) || !whole(p.substr(of + 4), s.count) || s.index < 1 ||
      s.index > s.count) {
    return std::nullopt;
  }
  return s;
}

void checkShardCoverage(const std::vector<std::filesystem::path>& summaries) {
  std::map<int, std::map<int, std::vector<std::string>>> byCount;  // N -> K -> files
  std::vector<std::string> problems;
  for (const auto& path : summaries) {
    if (const auto s = shardOfSummaryName(path)) {
      byCount[s->count][s->index].push_back(path.string());
    } else if (const std::string part = path.stem().extension().string();
               part.find("-of-") != std::string::npos &&
               part.find_first_not_of("0123456789-of.") == std::string::npos) {
      // batch-summary.0-of-2.tsv, .3-of-2: named as a shard that no --shard K/N writes.
      problems.push_back(path.string() + " is named as shard" + part.substr(1) +
                         ", which does not exist (shards are 1 to N); rename it batch-summary.K-of-N with 1 <= K <= N");
    }
  }
  for (const auto& [count, byIndex] : byCount) {
    const std::string of = " of " + std::to_string(count);
    std::vector<int> missing;
    for (int k = 1; k <= count; ++k) {
      const auto it = byIndex.find(k);
      if (it == byIndex.end()) {
        missing.push_back(k);
      } else if (it->second.size() > 1) {
        const std::size_t n = it->second.size();
        problems.push_back("shard " + std::to_string(k) + of + " is given " +
                           (n == 2 ? std::string("twice") : std::to_string(n) + " times") + " (" +
                           core::joined(it->second, ", ") +
                           "); give each shard's summary once, as .tsv or as .json");
      }
    }
    if (missing.empty()) continue;
    std::vector<std::string> numbers, given, runs;
    for (const int k : missing) {
      numbers.push_back(std::to_string(k));
      runs.push_back("--shard " + std::to_string(k) + "/" + std::to_string(count));
    }
    for (const auto& entry : byIndex) given.push_back(std::to_string(entry.first));
    problems.push_back((missing.size() == 1 ? "shard " : "shards ") + core::joined(numbers, ", ") + of +
                       (missing.size() == 1 ? " is" : " are") + " missing (summaries given for " +
                       (given.size() == 1 ? "shard " : "shards ") + core::joined(given, ", ") +
                       "); pass the summary of every shard K of " + std::to_string(count) +
                       " (batch-summary.K-of-" + std::to_string(count) + ".json or .tsv), or run batch " +
                       core::joined(runs, ", ") + " first");
  }
  if (!problems.empty()) throw InputError("batch-merge: " + core::joined(problems, "; "));
}

}  // namespace speaku2::pipeline
