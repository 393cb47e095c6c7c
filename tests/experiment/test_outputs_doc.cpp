// docs/outputs.md is the reference of the output files: its field tables (each under a marker
// `<!-- fields: NAME -->`) must list exactly what the program writes, both ways — no field written
// that the doc does not list, no field listed that is not written. Checked on `frugal simulate`'s
// summary.json for the square and the walk, the square's trajectory.csv header, and every study's
// summary.json (the studies run with the fake loop of study_fake.hpp: same writers, same layout).
//
// Field patterns (the backticked items of a table's first column): `a.b` nested keys, `x[].y` the
// elements of an array, `{a, b}` alternatives (nested allowed), `*` any one key, `**` any subtree
// (a field documented elsewhere, e.g. `config.**`: docs/configuration.md), `<NAME>` the fields of the
// table `<!-- fields: NAME -->` below that point.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "experiment/schema.hpp"
#include "experiment/study.hpp"
#include "experiment/study_push.hpp"
#include "experiment/study_fake.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;
using nlohmann::json;

namespace {

const char* const kDoc = "docs/outputs.md";

// Splits at top-level commas (not inside braces), trimming spaces.
std::vector<std::string> split_top(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (const char c : s) {
    if (c == '{') ++depth;
    if (c == '}') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& x : out) {
    const auto a = x.find_first_not_of(' '), b = x.find_last_not_of(' ');
    x = a == std::string::npos ? "" : x.substr(a, b - a + 1);
  }
  return out;
}

// Brace expansion: "a.{b, c}.d" -> {"a.b.d", "a.c.d"}.
std::vector<std::string> expand(const std::string& p) {
  const auto open = p.find('{');
  if (open == std::string::npos) return {p};
  int depth = 0;
  std::size_t close = open;
  for (; close < p.size(); ++close) {
    if (p[close] == '{') ++depth;
    if (p[close] == '}' && --depth == 0) break;
  }
  if (close >= p.size()) throw std::runtime_error(std::string(kDoc) + ": unbalanced braces in `" + p + "`");
  std::vector<std::string> out;
  for (const auto& alt : split_top(p.substr(open + 1, close - open - 1)))
    for (const auto& rest : expand(p.substr(0, open) + alt + p.substr(close + 1))) out.push_back(rest);
  return out;
}

// The tables of the doc: marker name -> documented patterns (with <NAME> references expanded).
std::map<std::string, std::vector<std::string>> documented_fields() {
  std::istringstream in(read_file(FRUGAL_SOURCE_DIR "/" + std::string(kDoc)));
  std::map<std::string, std::vector<std::string>> raw;
  std::string line, current;
  bool header = false;
  while (std::getline(in, line)) {
    const std::string marker = "<!-- fields: ";
    if (line.rfind(marker, 0) == 0) {
      current = line.substr(marker.size(), line.find(" -->") - marker.size());
      raw[current];
      header = true;
      continue;
    }
    if (current.empty()) continue;
    if (line.empty() || line[0] != '|') {
      if (!header) current.clear();  // the table ended
      continue;
    }
    if (line.rfind("|---", 0) == 0 || header) {  // the header row and the separator
      if (line.rfind("|---", 0) == 0) header = false;
      continue;
    }
    const std::string first = line.substr(1, line.find('|', 1) - 1);
    for (std::size_t a = first.find('`'); a != std::string::npos; a = first.find('`', a + 1)) {
      const auto b = first.find('`', a + 1);
      if (b == std::string::npos) break;
      for (const auto& item : split_top(first.substr(a + 1, b - a - 1)))
        for (const auto& p : expand(item)) raw[current].push_back(p);
      a = b;
    }
  }
  // <NAME> references: the patterns of that table appended.
  std::map<std::string, std::vector<std::string>> out;
  std::function<std::vector<std::string>(const std::string&, int)> resolve = [&](const std::string& name, int depth) {
    if (depth > 8) throw std::runtime_error(std::string(kDoc) + ": <" + name + "> refers to itself");
    const auto it = raw.find(name);
    if (it == raw.end()) throw std::runtime_error(std::string(kDoc) + ": no table <!-- fields: " + name + " -->");
    std::vector<std::string> ps;
    for (const auto& p : it->second) {
      const auto lt = p.find('<');
      if (lt == std::string::npos) {
        ps.push_back(p);
        continue;
      }
      const auto gt = p.find('>', lt);
      for (const auto& sub : resolve(p.substr(lt + 1, gt - lt - 1), depth + 1)) {
        std::string prefix = p.substr(0, lt);
        ps.push_back(prefix + sub);
      }
    }
    return ps;
  };
  for (const auto& [name, ps] : raw) out[name] = resolve(name, 0);
  return out;
}

std::vector<std::string> parts(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '.') {
      out.push_back(cur);
      cur.clear();
    } else if (path.compare(i, 2, "[]") == 0) {
      out.push_back(cur);
      cur = "[]";
      ++i;
      out.push_back(cur);
      cur.clear();
      if (i + 1 < path.size() && path[i + 1] == '.') ++i;
    } else {
      cur += path[i];
    }
  }
  if (!cur.empty()) out.push_back(cur);
  out.erase(std::remove(out.begin(), out.end(), std::string()), out.end());
  return out;
}

bool matches(const std::vector<std::string>& pat, std::size_t i, const std::vector<std::string>& path, std::size_t j) {
  if (i == pat.size()) return j == path.size();
  if (pat[i] == "**") return j < path.size();  // a subtree: at least one level
  if (j == path.size()) return false;
  if (pat[i] == "*" ? path[j] == "[]" : pat[i] != path[j]) return false;
  return matches(pat, i + 1, path, j + 1);
}

// The leaves of j as paths ("a.b", "x[].y"); an empty array ("x[]") or object is a leaf itself.
void leaves(const json& j, const std::string& path, std::set<std::string>& out) {
  const auto join = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) leaves(v, join(k), out);
  } else if (j.is_array() && !j.empty()) {
    for (const auto& v : j) leaves(v, path + "[]", out);
  } else {
    out.insert(j.is_array() ? path + "[]" : path);
  }
}

// Both ways: every written leaf is documented; every documented field is written (or under a written
// null, an empty array or object: an optional part absent in this output; or, documented as such an
// optional part, written as an object with fields).
void expect_documented(const std::string& what, const std::string& table, const std::set<std::string>& written) {
  static const auto doc = documented_fields();
  const auto it = doc.find(table);
  ASSERT_NE(it, doc.end()) << kDoc << " has no table `<!-- fields: " << table << " -->` for " << what;
  std::vector<std::vector<std::string>> pats;
  for (const auto& p : it->second) pats.push_back(parts(p));
  std::vector<std::vector<std::string>> paths;
  for (const auto& w : written) paths.push_back(parts(w));
  for (std::size_t k = 0; k < paths.size(); ++k) {
    bool ok = false;
    for (const auto& p : pats) ok = ok || matches(p, 0, paths[k], 0);
    EXPECT_TRUE(ok) << what << " writes `" << *std::next(written.begin(), k) << "`, which " << kDoc
                    << " does not list: add it to the table under `<!-- fields: " << table << " -->` "
                    << "(or a table it includes with <NAME>; field, unit, meaning), or stop writing it";
  }
  for (std::size_t m = 0; m < pats.size(); ++m) {
    bool ok = false;
    for (const auto& w : paths) {
      ok = ok || matches(pats[m], 0, w, 0);
      // An absent optional part: a written prefix of the pattern that is a leaf (null, [], {}).
      if (!ok && w.size() < pats[m].size()) {
        std::vector<std::string> prefix(pats[m].begin(), pats[m].begin() + static_cast<long>(w.size()));
        ok = matches(prefix, 0, w, 0);
      }
      // An optional part documented by its own row (null when absent) and written as an object.
      if (!ok && w.size() > pats[m].size()) {
        std::vector<std::string> prefix(w.begin(), w.begin() + static_cast<long>(pats[m].size()));
        ok = matches(pats[m], 0, prefix, 0);
      }
    }
    EXPECT_TRUE(ok) << kDoc << " lists `" << it->second[m] << "` under `<!-- fields: " << table << " -->`, but "
                    << what << " does not write it: remove it from the doc, or write it";
  }
}

std::set<std::string> leaves_of_file(const std::string& path) {
  std::set<std::string> out;
  leaves(json::parse(read_file(path)), "", out);
  return out;
}

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("frugal-test-outputs-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

}  // namespace

TEST(OutputsDoc, PatternsExpand) {
  EXPECT_EQ(expand("errors.{a, b}.{mean, max}"),
            (std::vector<std::string>{"errors.a.mean", "errors.a.max", "errors.b.mean", "errors.b.max"}));
  EXPECT_EQ(split_top("a, b.{c, d}, e"), (std::vector<std::string>{"a", "b.{c, d}", "e"}));
  EXPECT_TRUE(matches(parts("x[].*"), 0, parts("x[].y"), 0));
  EXPECT_FALSE(matches(parts("x[].y"), 0, parts("x.y"), 0));
  EXPECT_TRUE(matches(parts("config.**"), 0, parts("config.controller.hand.gain"), 0));
  EXPECT_FALSE(matches(parts("config.**"), 0, parts("config"), 0));
}

TEST(OutputsDoc, SimulateSummaryAndTrajectoryOfBothScenarios) {
  for (const Scenario scenario : {Scenario::square, Scenario::walk}) {
    const std::string name = scenario == Scenario::square ? "square" : "walk";
    RunConfig c = default_run_config(scenario);
    c.duration_s = 0.3;
    const std::string dir = fresh_dir("simulate-" + name);
    run_simulation(c, dir);
    const json s = json::parse(read_file(dir + "/summary.json"));
    EXPECT_EQ(s.at("schema"), kSimulateSchema);
    std::set<std::string> written = leaves_of_file(dir + "/summary.json");
    expect_documented("simulate --scenario " + name + " (summary.json)", "simulate." + name, written);
    std::istringstream csv(read_file(dir + "/trajectory.csv"));
    std::string header;
    std::getline(csv, header);
    std::set<std::string> columns;
    for (const auto& col : split_top(header)) columns.insert(col);
    expect_documented("simulate --scenario " + name + " (trajectory.csv columns)", "trajectory." + name, columns);
  }
}

TEST(OutputsDoc, EveryStudySummary) {
  const std::string dir = fresh_dir("studies");
  frugal::testing::FakeLoop fake;
  StudyOptions o = frugal::testing::quick_options(dir, fake);
  o.timing_repetitions = 2;
  run_study(StudyKind::All, o);
  for (const std::string study : {"noise", "ratio", "frequency", "cheapest", "headline", "square", "push"}) {
    const std::string path = dir + "/" + study + "/summary.json";
    EXPECT_EQ(json::parse(read_file(path)).at("schema"), study_schema(study));
    expect_documented("study " + study + " (" + study + "/summary.json)", "study." + study, leaves_of_file(path));
  }
  EXPECT_EQ(json::parse(read_file(dir + "/summary.json")).at("schema"), study_schema("all"));
  expect_documented("study all (summary.json)", "study.all", leaves_of_file(dir + "/summary.json"));
  // A stored run of a sharded study: {key, config, summary, shard}.
  const std::string sharded = fresh_dir("sharded");
  StudyOptions so = frugal::testing::quick_options(sharded, fake);
  so.shard = {1, 1};
  run_study(StudyKind::Ratio, so);
  std::set<std::string> run;
  for (const auto& e : fs::directory_iterator(sharded + "/ratio/runs"))
    if (e.path().extension() == ".json") {
      run = leaves_of_file(e.path().string());
      break;
    }
  expect_documented("a stored run (runs/<key>.json)", "stored_run", run);
}

// The push study's robust choice (a cheapest that gives up the margin, another that keeps it).
TEST(OutputsDoc, PushStudyWithARobustChoice) {
  const std::string dir = fresh_dir("push-robust");
  frugal::testing::FakeLoop fake;
  StudyOptions o = frugal::testing::quick_options(dir, fake);
  o.timing_repetitions = 2;
  o.run = frugal::testing::weak_below(fake, 40);
  const RunConfig ref = detail::reference_config(o);
  const PushResult r = run_push_study(o, frugal::testing::standing_at(ref, 25, 3));
  ASSERT_TRUE(r.robust && r.robust->chosen >= 0);
  expect_documented("study push with a robust choice (push/summary.json)", "study.push",
                    leaves_of_file(dir + "/push/summary.json"));
}
