// JSON forms of RunConfig (the --config file, also echoed as "config" in summary.json) and of
// RunSummary (summary.json). One field list per struct serves both directions, so a field added to
// a config struct needs one line here to be readable and written.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "experiment/io.hpp"
#include "experiment/run.hpp"

namespace frugal::experiment {

using nlohmann::json;

namespace {

std::string type_name(const json& j) { return j.type_name(); }

// A value as the file spelled it, cut short when long.
std::string shown(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// Reads the fields of one JSON object into a struct; every key must be consumed (finish()). A key of
// the wrong type or unknown is recorded as a problem and reading goes on, so that one pass reports
// every problem of a file; the field keeps its default.
class Reader {
 public:
  Reader(const json& j, std::string path, std::vector<ConfigProblem>& problems)
      : j_(j), path_(std::move(path)), problems_(problems) {
    if (!j.is_object()) {
      problems_.push_back({path_, "expected an object, got " + type_name(j) + " " + shown(j)});
      ok_ = false;
    }
  }
  void operator()(const char* key, double& out) {
    if (const json* v = find(key)) {
      if (!v->is_number()) return bad(key, "a number", *v);
      out = v->get<double>();
    }
  }
  void operator()(const char* key, int& out) {
    if (const json* v = find(key)) {
      if (!v->is_number() || v->get<double>() != std::floor(v->get<double>()) ||
          std::abs(v->get<double>()) > std::numeric_limits<int>::max())
        return bad(key, "an integer", *v);
      out = static_cast<int>(v->get<double>());
    }
  }
  void operator()(const char* key, std::uint64_t& out) {
    if (const json* v = find(key)) {
      if (v->is_number_unsigned()) out = v->get<std::uint64_t>();
      else if (v->is_number_integer() && v->get<std::int64_t>() >= 0) out = static_cast<std::uint64_t>(v->get<std::int64_t>());
      else return bad(key, "an integer in [0, 18446744073709551615]", *v);
    }
  }
  void operator()(const char* key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) return bad(key, "true or false", *v);
      out = v->get<bool>();
    }
  }
  void operator()(const char* key, std::string& out) {
    if (const json* v = find(key)) {
      if (!v->is_string()) return bad(key, "a string", *v);
      out = v->get<std::string>();
    }
  }
  void operator()(const char* key, Eigen::Vector3d& out) {
    if (const json* v = find(key)) {
      if (!v->is_array() || v->size() != 3) return bad(key, "an array of 3 numbers", *v);
      for (int i = 0; i < 3; ++i)
        if (!(*v)[static_cast<std::size_t>(i)].is_number()) return bad(key, "an array of 3 numbers", *v);
      for (int i = 0; i < 3; ++i) out[i] = (*v)[static_cast<std::size_t>(i)].get<double>();
    }
  }
  void operator()(const char* key, std::map<std::string, double>& out) {
    if (const json* v = find(key)) {
      if (!v->is_object()) return bad(key, "an object of numbers", *v);
      out.clear();
      for (auto it = v->begin(); it != v->end(); ++it) {
        if (!it->is_number()) {
          problems_.push_back({child(key) + "." + it.key(), "expected a number, got " + type_name(*it) + " " + shown(*it)});
          continue;
        }
        out[it.key()] = it->get<double>();
      }
    }
  }
  void operator()(const char* key, model::ServoReference::Sampling& out) {
    one_of(key, out, {{"held", model::ServoReference::Sampling::Held}, {"servo_rate", model::ServoReference::Sampling::ServoRate}});
  }
  void operator()(const char* key, Scenario& out) { one_of(key, out, {{"square", Scenario::square}, {"walk", Scenario::walk}}); }
  void operator()(const char* key, control::walking::Foot& out) {
    one_of(key, out, {{"left", control::walking::Foot::left}, {"right", control::walking::Foot::right}});
  }
  void operator()(const char* key, control::ModelTerms& out) {
    one_of(key, out, {{"every_period", control::ModelTerms::EveryPeriod}, {"at_refresh", control::ModelTerms::AtRefresh}});
  }
  void operator()(const char* key, control::RefreshTrigger& out) {
    one_of(key, out, {{"period", control::RefreshTrigger::Period}, {"state", control::RefreshTrigger::State}});
  }
  void operator()(const char* key, qp::FactorPrecision& out) {
    one_of(key, out, {{"double", qp::FactorPrecision::Double}, {"single", qp::FactorPrecision::Single}});
  }
  void operator()(const char* key, control::MimicMethod& out) {
    one_of(key, out, {{"eliminate", control::MimicMethod::Eliminate}, {"constrain", control::MimicMethod::Constrain}});
  }
  void operator()(const char* key, control::ServoConfig::Anchor& out) {
    one_of(key, out, {{"reference", control::ServoConfig::Anchor::Reference}, {"measured", control::ServoConfig::Anchor::Measured}});
  }
  // An enumeration given by the name of one of its values; anything else is a problem naming them all.
  template <class E>
  void one_of(const char* key, E& out, std::initializer_list<std::pair<const char*, E>> names) {
    const json* v = find(key);
    if (!v) return;
    if (v->is_string())
      for (const auto& [name, value] : names)
        if (v->get<std::string>() == name) {
          out = value;
          return;
        }
    std::string expected;
    for (const auto& [name, value] : names) expected += (expected.empty() ? "\"" : " or \"") + std::string(name) + "\"";
    bad(key, expected.c_str(), *v);
  }
  // A nested object read with its own field list.
  template <class T, class F>
  void object(const char* key, T& out, F&& fields) {
    if (const json* v = find(key)) {
      Reader r(*v, child(key), problems_);
      if (!r.ok_) return;
      fields(r, out);
      r.finish();
    }
  }
  // An array of objects, each read with the same field list over a default T; replaces out.
  template <class T, class F>
  void array(const char* key, std::vector<T>& out, F&& fields) {
    if (const json* v = find(key)) {
      if (!v->is_array()) return bad(key, "an array of objects", *v);
      out.clear();
      for (std::size_t i = 0; i < v->size(); ++i) {
        T item;
        Reader r((*v)[i], child(key) + "[" + std::to_string(i) + "]", problems_);
        if (!r.ok_) continue;
        fields(r, item);
        r.finish();
        out.push_back(std::move(item));
      }
    }
  }
  const json* find(const char* key) {
    known_.insert(key);
    if (!ok_) return nullptr;
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  void finish() const {
    if (!ok_) return;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (known_.count(it.key())) continue;
      std::string keys;
      for (const auto& k : known_) keys += (keys.empty() ? "" : ", ") + k;
      const std::string of = path_.empty() ? "" : " of '" + path_ + "'";
      problems_.push_back({child(it.key()), "unknown key, set to " + shown(it.value()) + " (known keys" + of + ": " + keys + ")"});
    }
  }
  std::string child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool ok() const { return ok_; }

 private:
  void bad(const char* key, const char* expected, const json& v) const {
    problems_.push_back({child(key), std::string("expected ") + expected + ", got " + type_name(v) + " " + shown(v)});
  }
  const json& j_;
  std::string path_;
  std::vector<ConfigProblem>& problems_;
  std::set<std::string> known_;
  bool ok_ = true;
};

// Writes the same field lists into a JSON object.
class Writer {
 public:
  explicit Writer(json& j) : j_(j) { j_ = json::object(); }
  template <class T>
  void operator()(const char* key, const T& value) { j_[key] = value; }
  void operator()(const char* key, const Eigen::Vector3d& v) { j_[key] = json::array({v.x(), v.y(), v.z()}); }
  void operator()(const char* key, const model::ServoReference::Sampling& r) {
    j_[key] = r == model::ServoReference::Sampling::Held ? "held" : "servo_rate";
  }
  void operator()(const char* key, const Scenario& v) { j_[key] = to_string(v); }
  void operator()(const char* key, const control::walking::Foot& f) { j_[key] = control::walking::to_string(f); }
  void operator()(const char* key, const control::MimicMethod& m) { j_[key] = control::to_string(m); }
  void operator()(const char* key, const control::ModelTerms& m) { j_[key] = control::to_string(m); }
  void operator()(const char* key, const control::RefreshTrigger& m) { j_[key] = control::to_string(m); }
  void operator()(const char* key, const qp::FactorPrecision& p) { j_[key] = std::string(qp::to_string(p)); }
  void operator()(const char* key, const control::ServoConfig::Anchor& a) {
    j_[key] = a == control::ServoConfig::Anchor::Reference ? "reference" : "measured";
  }
  template <class T, class F>
  void object(const char* key, const T& value, F&& fields) {
    json sub;
    Writer w(sub);
    fields(w, value);
    j_[key] = std::move(sub);
  }
  template <class T, class F>
  void array(const char* key, const std::vector<T>& values, F&& fields) {
    json list = json::array();
    for (const T& value : values) {
      json sub;
      Writer w(sub);
      fields(w, value);
      list.push_back(std::move(sub));
    }
    j_[key] = std::move(list);
  }

 private:
  json& j_;
};

// Field lists. C is the struct, const or not; V is a Reader or a Writer.
template <class V, class C>
void qp_fields(V& v, C& s) {
  v("max_iterations", s.max_iterations);
  v("feasibility_tol", s.feasibility_tol);
  v("zero_row_tol", s.zero_row_tol);
  v("dependency_tol", s.dependency_tol);
  v("dependent_residual_tol", s.dependent_residual_tol);
  v("stationarity_check_tol", s.stationarity_check_tol);
  v("primal_check_tol", s.primal_check_tol);
  v("proximal", s.proximal);
  v("proximal_epsilon", s.proximal_epsilon);
  v("proximal_max_outer", s.proximal_max_outer);
  v("proximal_tol", s.proximal_tol);
  v("proximal_stationarity_tol", s.proximal_stationarity_tol);
  v("factor_precision", s.factor_precision);
}

template <class V, class C>
void frame_task_fields(V& v, C& f) {
  v("frame", f.frame);
  v("gain", f.gain);
  v("position_weight", f.position_weight);
  v("orientation_weight", f.orientation_weight);
}

// The controller's configuration, one object per task and constraint (docs/controller.md).
template <class V, class C>
void controller_fields(V& v, C& c) {
  v("control_frequency_hz", c.control_frequency_hz);
  v.object("hand", c.hand, [](auto& w, auto& s) { frame_task_fields(w, s); });
  v.array("frame_tasks", c.frame_tasks, [](auto& w, auto& s) { frame_task_fields(w, s); });
  v.object("com", c.com, [](auto& w, auto& s) {
    w("gain", s.gain);
    w("weight_xy", s.weight_xy);
    w("weight_z", s.weight_z);
  });
  v.object("posture", c.posture, [](auto& w, auto& s) {
    w("gain", s.gain);
    w("weight", s.weight);
    w("group_weights", s.group_weights);
  });
  v.object("force_regularization", c.force_regularization, [](auto& w, auto& s) { w("weight", s.weight); });
  v.object("contact_acceleration", c.contact_acceleration, [](auto& w, auto& s) { w("gain", s.gain); });
  v.object("friction", c.friction, [](auto& w, auto& s) { w("coefficient", s.coefficient); });
  v.object("joint_limits", c.joint_limits, [](auto& w, auto& s) {
    w("damper_influence_rad", s.damper_influence_rad);
    w("damper_security_rad", s.damper_security_rad);
    w("damper_xi", s.damper_xi);
  });
  v.object("torque_limits", c.torque_limits, [](auto& w, auto& s) { w("scale", s.scale); });
  v("mimic_joints", c.mimic_joints);
  v("update_ratio", c.update_ratio);
  v("warm_start", c.warm_start);
  v("model_terms", c.model_terms);
  v("bias_update_ratio", c.bias_update_ratio);
  v("iteration_cap", c.iteration_cap);
  v("refresh_trigger", c.refresh_trigger);
  v("refresh_threshold", c.refresh_threshold);
  v.object("qp", c.qp, [](auto& w, auto& s) { qp_fields(w, s); });
  v("noise", c.noise);
  v("seed", c.seed);
  v.object("servo", c.servo, [](auto& w, auto& s) {
    w("feedforward_torque", s.feedforward_torque);
    w("integration_anchor", s.integration_anchor);
    w("reference_sampling", s.reference_sampling);
    w("reference_lead", s.reference_lead);
  });
}

template <class V, class C>
void sim_fields(V& v, C& s) {
  v("timestep_s", s.timestep_s);
  v("friction", s.friction);
}

template <class V, class C>
void square_fields(V& v, C& s) {
  v("side_m", s.side_m);
  v("lap_s", s.lap_s);
  v("sharp", s.sharp);
}

template <class V, class C>
void walk_fields(V& v, C& w) {
  v("steps", w.plan.steps);
  v("step_length_m", w.plan.step_length_m);
  v("foot_spacing_m", w.plan.foot_spacing_m);
  v("step_duration_s", w.plan.step_duration_s);
  v("double_support_s", w.plan.double_support_s);
  v("initial_double_support_s", w.plan.initial_double_support_s);
  v("final_double_support_s", w.plan.final_double_support_s);
  v("first_swing_foot", w.plan.first_swing);
  v("swing_height_m", w.swing_height_m);
  v("settle_s", w.settle_s);
  v("refresh_at_switch", w.refresh_at_switch);
  v.object("preview", w.preview, [](auto& x, auto& p) {
    x("dt_s", p.dt_s);
    x("horizon_s", p.horizon_s);
    x("zmp_weight", p.zmp_weight);
    x("jerk_weight", p.jerk_weight);
    x("com_height_m", p.com_height_m);
  });
}

template <class V, class C>
void push_fields(V& v, C& p) {
  v("force_world_N", p.force_world_N);
  v("start_s", p.start_s);
  v("duration_s", p.duration_s);
  v("body", p.body);
}

// NaN is written as null by nlohmann::json; read it back as NaN.
double number_or_nan(const json& j, const std::string& key) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) throw std::runtime_error("summary key '" + key + "': expected a number, got " + type_name(j));
  return j.get<double>();
}

const json& at(const json& j, const std::string& key, const std::string& path) {
  if (!j.is_object()) throw std::runtime_error("summary '" + path + "': expected an object");
  auto it = j.find(key);
  if (it == j.end()) throw std::runtime_error("summary: missing key '" + (path.empty() ? key : path + "." + key) + "'");
  return *it;
}

json stat_json(const Stat& s) { return {{"mean", s.mean}, {"max", s.max}}; }

// The measures a summary reports: its own, or for one made by hand the square's four fields.
std::vector<Measure> measures_of(const RunSummary& s) {
  if (!s.measures.empty()) return s.measures;
  return {{"hand_position_m", s.hand_position_m, kHandPositionThreshold_m, false},
          {"hand_orientation_rad", s.hand_orientation_rad, kHandOrientationThreshold_rad, false},
          {"com_m", s.com_m, kComThreshold_m, false},
          {"posture_m", s.posture_m, kPostureThreshold_m, false}};
}
Stat stat_from(const json& errors, const char* key) {
  const json& s = at(errors, key, "errors");
  const std::string p = std::string("errors.") + key;
  return {number_or_nan(at(s, "mean", p), p + ".mean"), number_or_nan(at(s, "max", p), p + ".max")};
}

}  // namespace

const char* to_string(Scenario s) { return s == Scenario::walk ? "walk" : "square"; }

RunConfig default_run_config(Scenario scenario) {
  RunConfig c;
  c.scenario = scenario;
  if (scenario == Scenario::walk) {
    c.controller = walk_controller_config();
    c.duration_s = 0;
  }
  return c;
}

double run_duration_s(const RunConfig& c) {
  return c.scenario == Scenario::walk && c.duration_s == 0 ? walk_duration_s(c.walk) : c.duration_s;
}

std::string describe_problems(const std::vector<ConfigProblem>& problems, const std::string& source) {
  auto line = [](const ConfigProblem& p) { return (p.field.empty() ? std::string("(top level)") : p.field) + ": " + p.message; };
  const std::string prefix = (source.empty() ? std::string("invalid configuration") : source) + ": ";
  if (problems.size() == 1) return prefix + line(problems.front());
  std::string out = prefix + std::to_string(problems.size()) + " problems:";
  for (const ConfigProblem& p : problems) out += "\n  " + line(p);
  return out;
}

RunConfig read_run_config(const std::string& path, std::optional<Scenario> scenario) {
  const std::string text = read_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path, e.what()));
  } catch (const json::out_of_range& e) {
    // 406: a number beyond the range of a double. nlohmann names the token but not where it is.
    const std::string what = e.what();
    const auto q0 = what.find('\''), q1 = what.rfind('\'');
    const std::string token = q0 != std::string::npos && q1 > q0 ? what.substr(q0 + 1, q1 - q0 - 1) : "";
    const auto at = token.empty() ? std::string::npos : text.find(token);
    const std::string line =
        at == std::string::npos ? "" : ":" + std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n'));
    throw std::runtime_error(fmt::format("{}{}: number {} is outside the range of a double (magnitude up to {:g})", path,
                                         line, token.empty() ? "?" : token, std::numeric_limits<double>::max()));
  }
  if (scenario && j.is_object()) j["scenario"] = to_string(*scenario);
  std::vector<ConfigProblem> problems;
  const RunConfig c = run_config_from_json(j, problems);
  for (ConfigProblem& p : config_problems(c)) problems.push_back(std::move(p));
  if (!problems.empty()) throw std::runtime_error(describe_problems(problems, path));
  return c;
}

RunConfig run_config_from_json(const json& j) {
  std::vector<ConfigProblem> problems;
  RunConfig c = run_config_from_json(j, problems);
  if (!problems.empty()) throw std::runtime_error(describe_problems(problems));
  return c;
}

RunConfig run_config_from_json(const json& j, std::vector<ConfigProblem>& problems) {
  Scenario scenario = Scenario::square;  // first: the other keys override its defaults
  {
    std::vector<ConfigProblem> ignored;  // reported by the full read below
    Reader s(j, "", ignored);
    if (s.ok()) s("scenario", scenario);
  }
  RunConfig c = default_run_config(scenario);
  Reader r(j, "", problems);
  if (!r.ok()) return c;
  r("robot", c.robot);
  r("scenario", c.scenario);
  r.object("controller", c.controller, [](auto& v, auto& s) { controller_fields(v, s); });
  r.object("sim", c.sim, [](auto& v, auto& s) { sim_fields(v, s); });
  r.object("square", c.square, [](auto& v, auto& s) { square_fields(v, s); });
  r.object("walk", c.walk, [](auto& v, auto& s) { walk_fields(v, s); });
  r("duration_s", c.duration_s);
  if (const json* p = r.find("push"); p && !p->is_null()) {
    sim::Push push;
    Reader pr(*p, "push", problems);
    if (pr.ok()) {
      push_fields(pr, push);
      pr.finish();
      c.push = push;
    }
  }
  r("record_qp_dir", c.record_qp_dir);
  r.finish();
  return c;
}

json to_json(const RunConfig& c) {
  json j;
  Writer w(j);
  w("robot", c.robot);
  w("scenario", c.scenario);
  w.object("controller", c.controller, [](auto& v, const auto& s) { controller_fields(v, s); });
  w.object("sim", c.sim, [](auto& v, const auto& s) { sim_fields(v, s); });
  w.object("square", c.square, [](auto& v, const auto& s) { square_fields(v, s); });
  w.object("walk", c.walk, [](auto& v, const auto& s) { walk_fields(v, s); });
  w("duration_s", c.duration_s);
  if (c.push) w.object("push", *c.push, [](auto& v, const auto& s) { push_fields(v, s); });
  else j["push"] = nullptr;
  w("record_qp_dir", c.record_qp_dir);
  return j;
}

json to_json(const RunSummary& s) {
  json j;
  j["fell"] = s.fell;
  j["fall_time_s"] = s.fell ? json(s.fall_time_s) : json(nullptr);
  j["diverged"] = s.diverged;
  j["divergence"] = s.diverged ? json(s.divergence) : json(nullptr);
  j["duration_s"] = s.duration_s;
  j["control_frequency_hz"] = s.control_frequency_hz;
  j["hand_gain"] = s.hand_gain;
  j["update_ratio"] = s.update_ratio;
  j["noise"] = s.noise;
  j["seed"] = s.seed;
  j["scenario"] = to_string(s.scenario);
  j["errors"] = json::object();
  j["thresholds"] = json::object();
  for (const Measure& m : measures_of(s)) {
    j["errors"][m.key] = m.lower_bound ? json{{"mean", m.stat.mean}, {"min", m.stat.min}} : stat_json(m.stat);
    j["thresholds"][m.key] = m.threshold;
  }
  j["meets_accuracy"] = s.meets_accuracy;
  j["active_set"] = {{"periods_with_inequality", s.active_set.periods_with_inequality},
                     {"inequality_share", s.active_set.inequality_share},
                     {"inequalities_mean", s.active_set.inequalities_mean},
                     {"inequalities_max", s.active_set.inequalities_max},
                     {"inequality_changes_mean", s.active_set.inequality_changes_mean},
                     {"inequality_changes_max", s.active_set.inequality_changes_max},
                     {"changes_max", s.active_set.changes_max}};
  if (s.walk)
    j["walk"] = {{"steps_planned", s.walk->steps_planned},
                 {"steps_completed", s.walk->steps_completed},
                 {"stopped_on_both_feet", s.walk->stopped_on_both_feet},
                 {"final_com_speed_mps", s.walk->final_com_speed_mps},
                 {"scuff_periods", s.walk->scuff_periods}};
  j["effort"] = {{"qp_solve_ms_per_s", s.qp_solve_ms_per_s},
                 {"controller_ms_per_s", s.controller_ms_per_s},
                 {"qp_iterations_mean", s.qp_iterations_mean}};
  j["qp_failures"] = s.qp_failures;
  j["qp_capped"] = s.qp_capped;
  j["refreshes"] = s.refreshes;
  j["control_periods"] = s.control_periods;
  j["wall_time_s"] = s.wall_time_s;
  j["final_com_error_m"] = s.final_com_error_m;   // NaN is written as null
  j["final_com_speed_mps"] = s.final_com_speed_mps;
  return j;
}

RunSummary summary_from_json(const json& j) {
  RunSummary s;
  auto bool_at = [&](const char* key) {
    const json& v = at(j, key, "");
    if (!v.is_boolean()) throw std::runtime_error(std::string("summary key '") + key + "': expected true or false");
    return v.get<bool>();
  };
  auto int_at = [&](const char* key) {
    const json& v = at(j, key, "");
    if (!v.is_number_integer()) throw std::runtime_error(std::string("summary key '") + key + "': expected an integer");
    return v.get<long long>();
  };
  s.fell = bool_at("fell");
  const json& ft = at(j, "fall_time_s", "");
  s.fall_time_s = ft.is_null() ? -1.0 : number_or_nan(ft, "fall_time_s");
  if (auto it = j.find("diverged"); it != j.end()) {  // absent from summaries written before it existed
    if (!it->is_boolean()) throw std::runtime_error("summary key 'diverged': expected true or false");
    s.diverged = it->get<bool>();
    const json& why = at(j, "divergence", "");
    if (s.diverged && !why.is_string()) throw std::runtime_error("summary key 'divergence': expected a string");
    if (s.diverged) s.divergence = why.get<std::string>();
  }
  s.duration_s = number_or_nan(at(j, "duration_s", ""), "duration_s");
  s.control_frequency_hz = number_or_nan(at(j, "control_frequency_hz", ""), "control_frequency_hz");
  s.hand_gain = number_or_nan(at(j, "hand_gain", ""), "hand_gain");
  s.update_ratio = static_cast<int>(int_at("update_ratio"));
  s.noise = number_or_nan(at(j, "noise", ""), "noise");
  const json& seed = at(j, "seed", "");  // up to 2⁶⁴ − 1: not through a signed integer
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<long long>() >= 0))
    throw std::runtime_error("summary key 'seed': expected a non-negative integer");
  s.seed = seed.get<std::uint64_t>();
  if (auto it = j.find("scenario"); it != j.end()) {
    if (*it == "walk") s.scenario = Scenario::walk;
    else if (*it != "square") throw std::runtime_error("summary key 'scenario': expected \"square\" or \"walk\", got " + it->dump());
  }
  const json& e = at(j, "errors", "");
  const json& thresholds = at(j, "thresholds", "");
  if (!e.is_object()) throw std::runtime_error("summary 'errors': expected an object");
  for (auto it = e.begin(); it != e.end(); ++it) {
    Measure m;
    m.key = it.key();
    const std::string p = "errors." + m.key;
    m.lower_bound = it->contains("min");
    m.stat.mean = number_or_nan(at(*it, "mean", p), p + ".mean");
    (m.lower_bound ? m.stat.min : m.stat.max) =
        number_or_nan(at(*it, m.lower_bound ? "min" : "max", p), p + (m.lower_bound ? ".min" : ".max"));
    m.threshold = number_or_nan(at(thresholds, m.key, "thresholds"), "thresholds." + m.key);
    s.measures.push_back(m);
  }
  if (s.scenario == Scenario::square) {
    s.hand_position_m = stat_from(e, "hand_position_m");
    s.hand_orientation_rad = stat_from(e, "hand_orientation_rad");
    s.com_m = stat_from(e, "com_m");
    s.posture_m = stat_from(e, "posture_m");
  }
  s.meets_accuracy = bool_at("meets_accuracy");
  if (auto it = j.find("active_set"); it != j.end()) {
    const json& a = *it;
    s.active_set.inequality_share = number_or_nan(at(a, "inequality_share", "active_set"), "active_set.inequality_share");
    s.active_set.inequalities_mean = number_or_nan(at(a, "inequalities_mean", "active_set"), "active_set.inequalities_mean");
    s.active_set.inequalities_max = at(a, "inequalities_max", "active_set").get<int>();
    s.active_set.inequality_changes_mean =
        number_or_nan(at(a, "inequality_changes_mean", "active_set"), "active_set.inequality_changes_mean");
    s.active_set.inequality_changes_max = at(a, "inequality_changes_max", "active_set").get<int>();
    for (auto [key, field] : {std::pair{"periods_with_inequality", &ActiveSetStats::periods_with_inequality},
                              std::pair{"changes_max", &ActiveSetStats::changes_max}})
      if (auto f = a.find(key); f != a.end()) {
        if (!f->is_number_integer())
          throw std::runtime_error(std::string("summary key 'active_set.") + key + "': expected an integer");
        s.active_set.*field = f->get<int>();
      }
  }
  if (auto it = j.find("walk"); it != j.end()) {
    const json& w = *it;
    WalkOutcome o;
    o.steps_planned = at(w, "steps_planned", "walk").get<int>();
    o.steps_completed = at(w, "steps_completed", "walk").get<int>();
    o.stopped_on_both_feet = at(w, "stopped_on_both_feet", "walk").get<bool>();
    o.final_com_speed_mps = number_or_nan(at(w, "final_com_speed_mps", "walk"), "walk.final_com_speed_mps");
    o.scuff_periods = at(w, "scuff_periods", "walk").get<int>();
    s.walk = o;
  }
  const json& f = at(j, "effort", "");
  s.qp_solve_ms_per_s = number_or_nan(at(f, "qp_solve_ms_per_s", "effort"), "effort.qp_solve_ms_per_s");
  s.controller_ms_per_s = number_or_nan(at(f, "controller_ms_per_s", "effort"), "effort.controller_ms_per_s");
  s.qp_iterations_mean = number_or_nan(at(f, "qp_iterations_mean", "effort"), "effort.qp_iterations_mean");
  s.qp_failures = static_cast<int>(int_at("qp_failures"));
  s.control_periods = static_cast<int>(int_at("control_periods"));
  if (j.contains("qp_capped")) s.qp_capped = static_cast<int>(int_at("qp_capped"));  // absent before the levers
  if (j.contains("refreshes")) s.refreshes = int_at("refreshes");
  if (auto it = j.find("wall_time_s"); it != j.end()) s.wall_time_s = number_or_nan(*it, "wall_time_s");
  for (auto [key, field] : {std::pair{"final_com_error_m", &RunSummary::final_com_error_m},
                            std::pair{"final_com_speed_mps", &RunSummary::final_com_speed_mps}})
    if (auto it = j.find(key); it != j.end()) s.*field = number_or_nan(*it, key);
  // Summaries written before the two were folded into "active_set" (stored study runs) keep theirs here.
  if (auto it = j.find("constraints"); it != j.end()) {
    for (auto [key, field] : {std::pair{"qp_active_inequality_periods", &ActiveSetStats::periods_with_inequality},
                              std::pair{"active_inequalities_max", &ActiveSetStats::inequalities_max},
                              std::pair{"qp_iterations_max", &ActiveSetStats::changes_max}}) {
      const json& v = at(*it, key, "constraints");
      if (!v.is_number_integer())
        throw std::runtime_error(std::string("summary key 'constraints.") + key + "': expected an integer");
      s.active_set.*field = v.get<int>();
    }
  }
  return s;
}

}  // namespace frugal::experiment
