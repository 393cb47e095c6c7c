// JSON forms of RunConfig (the --config file, also echoed as "config" in summary.json) and of
// RunSummary (summary.json). One field list per struct serves both directions, so a field added to
// a config struct needs one line here to be readable and written.
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "experiment/run.hpp"

namespace frugal::experiment {

using nlohmann::json;

namespace {

std::string type_name(const json& j) { return j.type_name(); }

// Reads the fields of one JSON object into a struct; every key must be consumed (finish()).
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j.is_object())
      throw std::runtime_error("config " + where() + ": expected an object, got " + type_name(j));
  }
  void operator()(const char* key, double& out) {
    if (const json* v = find(key)) {
      if (!v->is_number()) throw bad(key, "a number", *v);
      out = v->get<double>();
    }
  }
  void operator()(const char* key, int& out) {
    if (const json* v = find(key)) {
      if (!v->is_number() || v->get<double>() != std::floor(v->get<double>()) ||
          std::abs(v->get<double>()) > std::numeric_limits<int>::max())
        throw bad(key, "an integer", *v);
      out = static_cast<int>(v->get<double>());
    }
  }
  void operator()(const char* key, std::uint64_t& out) {
    if (const json* v = find(key)) {
      if (v->is_number_unsigned()) out = v->get<std::uint64_t>();
      else if (v->is_number_integer() && v->get<std::int64_t>() >= 0) out = static_cast<std::uint64_t>(v->get<std::int64_t>());
      else throw bad(key, "a non-negative integer", *v);
    }
  }
  void operator()(const char* key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) throw bad(key, "true or false", *v);
      out = v->get<bool>();
    }
  }
  void operator()(const char* key, std::string& out) {
    if (const json* v = find(key)) {
      if (!v->is_string()) throw bad(key, "a string", *v);
      out = v->get<std::string>();
    }
  }
  void operator()(const char* key, Eigen::Vector3d& out) {
    if (const json* v = find(key)) {
      if (!v->is_array() || v->size() != 3) throw bad(key, "an array of 3 numbers", *v);
      for (int i = 0; i < 3; ++i) {
        if (!(*v)[static_cast<std::size_t>(i)].is_number()) throw bad(key, "an array of 3 numbers", *v);
        out[i] = (*v)[static_cast<std::size_t>(i)].get<double>();
      }
    }
  }
  void operator()(const char* key, std::map<std::string, double>& out) {
    if (const json* v = find(key)) {
      if (!v->is_object()) throw bad(key, "an object of numbers", *v);
      out.clear();
      for (auto it = v->begin(); it != v->end(); ++it) {
        if (!it->is_number())
          throw std::runtime_error("config key '" + child(key) + "." + it.key() + "': expected a number, got " +
                                   type_name(*it) + " " + it->dump());
        out[it.key()] = it->get<double>();
      }
    }
  }
  void operator()(const char* key, model::ServoReference::Sampling& out) {
    if (const json* v = find(key)) {
      using RS = model::ServoReference::Sampling;
      if (v->is_string() && v->get<std::string>() == "held") out = RS::Held;
      else if (v->is_string() && v->get<std::string>() == "servo_rate") out = RS::ServoRate;
      else throw bad(key, "\"held\" or \"servo_rate\"", *v);
    }
  }
  void operator()(const char* key, control::MimicMethod& out) {
    if (const json* v = find(key)) {
      if (v->is_string() && v->get<std::string>() == "eliminate") out = control::MimicMethod::Eliminate;
      else if (v->is_string() && v->get<std::string>() == "constrain") out = control::MimicMethod::Constrain;
      else throw bad(key, "\"eliminate\" or \"constrain\"", *v);
    }
  }
  void operator()(const char* key, control::ServoConfig::Anchor& out) {
    if (const json* v = find(key)) {
      if (v->is_string() && v->get<std::string>() == "reference") out = control::ServoConfig::Anchor::Reference;
      else if (v->is_string() && v->get<std::string>() == "measured") out = control::ServoConfig::Anchor::Measured;
      else throw bad(key, "\"reference\" or \"measured\"", *v);
    }
  }
  // A nested object read with its own field list.
  template <class T, class F>
  void object(const char* key, T& out, F&& fields) {
    if (const json* v = find(key)) {
      Reader r(*v, child(key));
      fields(r, out);
      r.finish();
    }
  }
  // An array of objects, each read with the same field list over a default T; replaces out.
  template <class T, class F>
  void array(const char* key, std::vector<T>& out, F&& fields) {
    if (const json* v = find(key)) {
      if (!v->is_array()) throw bad(key, "an array of objects", *v);
      out.clear();
      for (std::size_t i = 0; i < v->size(); ++i) {
        T item;
        Reader r((*v)[i], child(key) + "[" + std::to_string(i) + "]");
        fields(r, item);
        r.finish();
        out.push_back(std::move(item));
      }
    }
  }
  const json* find(const char* key) {
    known_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (known_.count(it.key())) continue;
      std::string keys;
      for (const auto& k : known_) keys += (keys.empty() ? "" : ", ") + k;
      throw std::runtime_error("config: unknown key '" + child(it.key()) + "' (known keys" +
                               (path_.empty() ? "" : " of '" + path_ + "'") + ": " + keys + ")");
    }
  }
  std::string child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  std::string where() const { return path_.empty() ? "(top level)" : "'" + path_ + "'"; }
  std::runtime_error bad(const char* key, const char* expected, const json& v) const {
    return std::runtime_error("config key '" + child(key) + "': expected " + expected + ", got " + type_name(v) +
                              " " + v.dump());
  }
  const json& j_;
  std::string path_;
  std::set<std::string> known_;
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
  void operator()(const char* key, const control::MimicMethod& m) { j_[key] = control::to_string(m); }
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
  v("proximal", s.proximal);
  v("proximal_epsilon", s.proximal_epsilon);
  v("proximal_max_outer", s.proximal_max_outer);
  v("proximal_tol", s.proximal_tol);
  v("proximal_stationarity_tol", s.proximal_stationarity_tol);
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
Stat stat_from(const json& errors, const char* key) {
  const json& s = at(errors, key, "errors");
  const std::string p = std::string("errors.") + key;
  return {number_or_nan(at(s, "mean", p), p + ".mean"), number_or_nan(at(s, "max", p), p + ".max")};
}

}  // namespace

RunConfig run_config_from_json(const json& j) {
  RunConfig c;
  Reader r(j, "");
  r("robot", c.robot);
  r.object("controller", c.controller, [](auto& v, auto& s) { controller_fields(v, s); });
  r.object("sim", c.sim, [](auto& v, auto& s) { sim_fields(v, s); });
  r.object("square", c.square, [](auto& v, auto& s) { square_fields(v, s); });
  r("duration_s", c.duration_s);
  if (const json* p = r.find("push"); p && !p->is_null()) {
    sim::Push push;
    Reader pr(*p, "push");
    push_fields(pr, push);
    pr.finish();
    c.push = push;
  }
  r("record_qp_dir", c.record_qp_dir);
  r.finish();
  return c;
}

json to_json(const RunConfig& c) {
  json j;
  Writer w(j);
  w("robot", c.robot);
  w.object("controller", c.controller, [](auto& v, const auto& s) { controller_fields(v, s); });
  w.object("sim", c.sim, [](auto& v, const auto& s) { sim_fields(v, s); });
  w.object("square", c.square, [](auto& v, const auto& s) { square_fields(v, s); });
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
  j["duration_s"] = s.duration_s;
  j["control_frequency_hz"] = s.control_frequency_hz;
  j["hand_gain"] = s.hand_gain;
  j["update_ratio"] = s.update_ratio;
  j["noise"] = s.noise;
  j["seed"] = s.seed;
  j["errors"] = {{"hand_position_m", stat_json(s.hand_position_m)},
                 {"hand_orientation_rad", stat_json(s.hand_orientation_rad)},
                 {"com_m", stat_json(s.com_m)},
                 {"posture_m", stat_json(s.posture_m)}};
  j["thresholds"] = {{"hand_position_m", kHandPositionThreshold_m},
                     {"hand_orientation_rad", kHandOrientationThreshold_rad},
                     {"com_m", kComThreshold_m},
                     {"posture_m", kPostureThreshold_m}};
  j["meets_accuracy"] = s.meets_accuracy;
  j["effort"] = {{"qp_solve_ms_per_s", s.qp_solve_ms_per_s},
                 {"controller_ms_per_s", s.controller_ms_per_s},
                 {"qp_iterations_mean", s.qp_iterations_mean}};
  j["qp_failures"] = s.qp_failures;
  j["control_periods"] = s.control_periods;
  j["wall_time_s"] = s.wall_time_s;
  j["final_com_error_m"] = s.final_com_error_m;   // NaN is written as null
  j["final_com_speed_mps"] = s.final_com_speed_mps;
  j["constraints"] = {{"qp_active_inequality_periods", s.qp_active_inequality_periods},
                      {"active_inequalities_max", s.active_inequalities_max},
                      {"qp_iterations_max", s.qp_iterations_max}};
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
  s.duration_s = number_or_nan(at(j, "duration_s", ""), "duration_s");
  s.control_frequency_hz = number_or_nan(at(j, "control_frequency_hz", ""), "control_frequency_hz");
  s.hand_gain = number_or_nan(at(j, "hand_gain", ""), "hand_gain");
  s.update_ratio = static_cast<int>(int_at("update_ratio"));
  s.noise = number_or_nan(at(j, "noise", ""), "noise");
  s.seed = static_cast<std::uint64_t>(int_at("seed"));
  const json& e = at(j, "errors", "");
  s.hand_position_m = stat_from(e, "hand_position_m");
  s.hand_orientation_rad = stat_from(e, "hand_orientation_rad");
  s.com_m = stat_from(e, "com_m");
  s.posture_m = stat_from(e, "posture_m");
  s.meets_accuracy = bool_at("meets_accuracy");
  const json& f = at(j, "effort", "");
  s.qp_solve_ms_per_s = number_or_nan(at(f, "qp_solve_ms_per_s", "effort"), "effort.qp_solve_ms_per_s");
  s.controller_ms_per_s = number_or_nan(at(f, "controller_ms_per_s", "effort"), "effort.controller_ms_per_s");
  s.qp_iterations_mean = number_or_nan(at(f, "qp_iterations_mean", "effort"), "effort.qp_iterations_mean");
  s.qp_failures = static_cast<int>(int_at("qp_failures"));
  s.control_periods = static_cast<int>(int_at("control_periods"));
  if (auto it = j.find("wall_time_s"); it != j.end()) s.wall_time_s = number_or_nan(*it, "wall_time_s");
  for (auto [key, field] : {std::pair{"final_com_error_m", &RunSummary::final_com_error_m},
                            std::pair{"final_com_speed_mps", &RunSummary::final_com_speed_mps}})
    if (auto it = j.find(key); it != j.end()) s.*field = number_or_nan(*it, key);
  if (auto it = j.find("constraints"); it != j.end()) {
    for (auto [key, field] : {std::pair{"qp_active_inequality_periods", &RunSummary::qp_active_inequality_periods},
                              std::pair{"active_inequalities_max", &RunSummary::active_inequalities_max},
                              std::pair{"qp_iterations_max", &RunSummary::qp_iterations_max}}) {
      const json& v = at(*it, key, "constraints");
      if (!v.is_number_integer())
        throw std::runtime_error(std::string("summary key 'constraints.") + key + "': expected an integer");
      s.*field = v.get<int>();
    }
  }
  return s;
}

}  // namespace frugal::experiment
