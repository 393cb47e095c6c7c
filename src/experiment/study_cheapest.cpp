#include "experiment/study_cheapest.hpp"

#include <filesystem>

#include "experiment/io.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

CheapestResult run_cheapest_search(const StudyOptions& o) {
  TuneOptions t = tune_options(o, default_budget(o.base.scenario));
  t.dir = study_dir(o, "cheapest");
  return run_tune(t);
}

std::optional<RunConfig> find_cheapest_config(const StudyOptions& o, std::string& source) {
  // A file that is missing, unreadable, without the configuration or from a run with another --quick
  // falls through to the next source.
  const auto config_in = [&](const std::string& path, const char* pointer, const char* quick) -> std::optional<RunConfig> {
    if (!fs::is_regular_file(path)) return std::nullopt;
    try {
      const json j = json::parse(read_file(path));
      const json::json_pointer at(pointer), quick_at(quick);
      if (!j.contains(at) || j.at(at).is_null()) return std::nullopt;
      if (j.contains(quick_at) && j.at(quick_at).get<bool>() != o.quick) return std::nullopt;
      RunConfig c = run_config_from_json(j.at(at));
      source = path;
      return c;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  if (auto c = config_in(o.out_dir + "/summary.json", "/cheapest_config", "/options/quick")) return c;
  if (auto c = config_in(study_dir(o, "cheapest") + "/summary.json", "/cheapest_config", "/quick")) return c;
  const CheapestResult c = run_cheapest_search(o);
  source = c.cheapest() ? "tuner (sequential re-measurement)" : "none";
  return c.cheapest() ? std::optional<RunConfig>(c.cheapest()->config) : std::nullopt;
}

}  // namespace frugal::experiment
