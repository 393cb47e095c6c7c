#include "experiment/study_square.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "experiment/io.hpp"
#include "experiment/study_cheapest.hpp"
#include "model/robot_description.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {

struct HandPath {
  std::vector<double> t, ref_y, ref_z, hand_y, hand_z, e_x;
  std::vector<Eigen::Vector3d> ref, hand;
};

HandPath read_trajectory(const std::string& path) {
  HandPath p;
  const auto rows = read_csv(path);
  auto num = [&](const std::map<std::string, std::string>& r, const char* key) {
    const auto it = r.find(key);
    if (it == r.end()) throw std::runtime_error(fmt::format("{}: no column '{}'", path, key));
    return std::stod(it->second);
  };
  for (const auto& r : rows) {
    p.t.push_back(num(r, "t_s"));
    p.ref_y.push_back(num(r, "ref_y_m"));
    p.ref_z.push_back(num(r, "ref_z_m"));
    p.hand_y.push_back(num(r, "hand_y_m"));
    p.hand_z.push_back(num(r, "hand_z_m"));
    p.e_x.push_back(num(r, "e_hand_position_m"));
    p.ref.emplace_back(num(r, "ref_x_m"), p.ref_y.back(), p.ref_z.back());
    p.hand.emplace_back(num(r, "hand_x_m"), p.hand_y.back(), p.hand_z.back());
  }
  if (rows.empty()) throw std::runtime_error(path + ": no samples");
  return p;
}

std::string path_dat(const HandPath& p) {
  Table t({"t_s", "ref_y_m", "ref_z_m", "hand_y_m", "hand_z_m", "e_hand_position_m"});
  for (std::size_t i = 0; i < p.t.size(); ++i)
    t.row().add(p.t[i]).add(p.ref_y[i]).add(p.ref_z[i]).add(p.hand_y[i]).add(p.hand_z[i]).add(p.e_x[i]);
  return t.dat();
}

std::vector<Eigen::Vector3d> subsample(const std::vector<Eigen::Vector3d>& v, std::size_t max_points) {
  if (v.size() <= max_points) return v;
  std::vector<Eigen::Vector3d> out;
  const double step = static_cast<double>(v.size() - 1) / (max_points - 1);
  for (std::size_t i = 0; i < max_points; ++i) out.push_back(v[static_cast<std::size_t>(std::round(i * step))]);
  return out;
}

Figure square_figure(const std::optional<RunConfig>& cheapest) {
  const std::string cheap_label = cheapest ? "cheapest (" + describe(*cheapest, ", warm") + ")" : "";
  Panel yz;
  yz.title = "left hand in the y–z plane";
  yz.xlabel = "y [m] (world)";
  yz.ylabel = "z [m] (world)";
  yz.key = "inside center center";  // the square's empty middle: an outside key hid the x label
  yz.commands = {"set size ratio -1", "set format x '%.2f'", "set format y '%.2f'"};
  yz.series.push_back({"desired square", "reference.dat", "2:3", "lines", "lw 5 lc rgb '#66bb66'"});
  yz.series.push_back({"reference (" + describe_standard() + ")", "reference.dat", "4:5", "lines", "lw 2 lc rgb '#1f77b4'"});
  if (cheapest) yz.series.push_back({cheap_label, "cheapest.dat", "4:5", "lines", "lw 2 dt 2 lc rgb '#d62728'"});
  Panel ex;
  ex.title = "hand position error over time";
  ex.xlabel = "time t [s]";
  ex.ylabel = "hand position error e_x [m]";
  ex.logy = true;
  ex.key = "inside top right";
  ex.commands = {"set yrange [*:1e-1]"};  // room above the 1e-3 threshold for the key
  ex.series.push_back({"reference", "reference.dat", "1:6", "lines", "lw 2 lc rgb '#1f77b4'"});
  if (cheapest) ex.series.push_back({cheap_label, "cheapest.dat", "1:6", "lines", "lw 2 lc rgb '#d62728'"});
  ex.thresholds.push_back({kHandPositionThreshold_m, "Table I: 10^{-3} m"});
  Figure fig;
  fig.cols = 2;
  fig.width_px = 1500;
  fig.height_px = 700;
  fig.title = "Left hand motion (paper Fig. 6)";
  fig.panels = {yz, ex};
  return fig;
}

// The robot at its nominal pose with the desired square and the (cheapest case's) hand trace.
void render_snapshot(const StudyOptions& o, const HandPath& reference, const HandPath& traced, SquareResult& r) {
  try {
    const auto robot = model::load_robot_description(o.robot.empty() ? model::default_robot_path() : o.robot);
    sim::Simulator simulator(robot);
    simulator.reset_to_nominal();
    sim::RenderOptions ro;
    ro.polyline = subsample(reference.ref, 200);
    ro.trace = subsample(traced.hand, 400);
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    for (const auto& p : ro.polyline) center += p;
    center /= static_cast<double>(ro.polyline.size());
    ro.lookat = Eigen::Vector3d(center.x(), center.y(), 0.5 * (center.z() + 0.9));
    ro.distance_m = 2.6;
    sim::render_png(robot, simulator.q(), ro, study_dir(o, "square") + "/snapshot.png");
    r.snapshot = "square/snapshot.png";
  } catch (const std::exception& e) {
    r.snapshot_error = e.what();
    fmt::print(stderr, "frugal: snapshot skipped: {}\n", e.what());
  }
}

}  // namespace

SquareResult run_square_study(const StudyOptions& o, std::optional<RunConfig> cheapest) {
  validate(o);
  const std::string dir = study_dir(o, "square");
  SquareResult r;
  r.cheapest_source = "given";
  if (!cheapest) cheapest = find_cheapest_config(o, r.cheapest_source);
  // Own store, no sharing: these runs must leave their trajectory files here.
  const RunStore store((fs::path(dir) / "runs").string());
  std::vector<RunJob> jobs{RunJob{reference_config(o), "", dir + "/reference", true}};
  if (cheapest) jobs.push_back(RunJob{*cheapest, "", dir + "/cheapest", true});
  for (auto& j : jobs) j.cache = fs::is_regular_file(j.out_dir + "/trajectory.csv");
  const auto runs = batch(o, store, jobs, "square");
  r.reference = {jobs[0].config, runs[0]};
  if (cheapest) r.cheapest = RunRecord{jobs[1].config, runs[1]};

  std::vector<HandPath> paths;
  for (const auto& j : jobs) {
    paths.push_back(read_trajectory(j.out_dir + "/trajectory.csv"));
    write_text(j.out_dir + ".dat", path_dat(paths.back()));
  }
  render_figure(square_figure(cheapest), dir, "square");
  if (o.render_snapshot) render_snapshot(o, paths[0], paths.back(), r);
  write_summary(dir, "square", to_json(r));
  return r;
}

json to_json(const SquareResult& r) {
  json j = {{"study", "square"},
            {"figure", "square/square.png"},
            {"cheapest_source", r.cheapest_source},
            {"reference", to_json(r.reference)},
            {"cheapest", r.cheapest ? to_json(*r.cheapest) : json(nullptr)},
            {"snapshot", r.snapshot ? json(*r.snapshot) : json(nullptr)}};
  if (!r.snapshot_error.empty()) j["snapshot_error"] = r.snapshot_error;
  return j;
}

}  // namespace frugal::experiment
