#include "experiment/shard.hpp"

#include <fmt/format.h>

#include <cctype>

#include "experiment/parallel.hpp"

namespace frugal::experiment {

bool Shard::owns(const std::string& key) const {
  if (!active()) return true;
  return static_cast<int>(fnv1a64(key) % static_cast<std::uint64_t>(count)) == index - 1;
}

std::string Shard::str() const { return fmt::format("{}/{}", index, count); }

namespace {
// A decimal integer of at most 6 digits, nothing else.
bool parse_count(const std::string& s, int& out) {
  if (s.empty() || s.size() > 6) return false;
  for (const char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  out = std::stoi(s);
  return true;
}
}  // namespace

Shard parse_shard(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument(fmt::format("study: --shard '{}': {}", text, why));
  };
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parse_count(text.substr(0, slash), s.index) ||
      !parse_count(text.substr(slash + 1), s.count))
    throw bad("expected I/N, two integers, e.g. 2/4 for the second of four shares");
  if (s.count < 1 || s.count > kMaxShards) throw bad(fmt::format("N must be in [1, {}]", kMaxShards));
  if (s.index < 1 || s.index > s.count)
    throw bad(fmt::format("I must be in [1, {}]: shares are numbered from 1, as in Slurm's --array=1-{}", s.count,
                          s.count));
  return s;
}

}  // namespace frugal::experiment
