#include "experiment/study_gait.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/study_scenario.hpp"
#include "experiment/support_polygon.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

using namespace detail;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using Corners = std::vector<Eigen::Vector2d>;

// The sole's contact points of each foot in its foot frame's horizontal plane (the robot's nominal state).
std::array<Corners, 2> sole_offsets(const model::Model& model) {
  sim::Simulator sim(model.description());
  sim.reset_to_nominal();
  model::Data data(model);
  model::compute_terms(model, data, sim.q(), sim.v());
  std::array<Corners, 2> out;
  for (int k = 0; k < 2; ++k) {
    const model::Pose foot = model::frame_pose(model, data, k == 0 ? model.left_foot() : model.right_foot());
    for (model::FrameId c : k == 0 ? model.left_foot_contacts() : model.right_foot_contacts())
      out[static_cast<std::size_t>(k)].push_back((foot.R.transpose() * (model::frame_pose(model, data, c).p - foot.p)).head<2>());
  }
  return out;
}

// One sole per stance of each foot (a run of periods with its contact active), where the foot stood in
// the middle of it; the plan is straight, so the sole keeps the start's heading.
std::vector<Corners> footprints(const std::vector<WalkSample>& rows, const std::array<Corners, 2>& soles) {
  std::vector<Corners> out;
  for (int k = 0; k < 2; ++k) {
    std::size_t i = 0;
    while (i < rows.size()) {
      const auto active = [&](std::size_t j) { return k == 0 ? rows[j].left_active : rows[j].right_active; };
      if (!active(i)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < rows.size() && active(j)) ++j;
      const WalkSample& mid = rows[(i + j) / 2];
      const Eigen::Vector2d p = (k == 0 ? mid.left_foot_m : mid.right_foot_m).head<2>();
      Corners c;
      for (const auto& o : soles[static_cast<std::size_t>(k)]) c.push_back(p + o);
      out.push_back(convex_hull(c));
      i = j;
    }
  }
  return out;
}

std::string footprints_dat(const std::vector<Corners>& soles) {
  std::string s = "# x_m y_m: one closed sole outline per block\n";
  for (const Corners& c : soles) {
    for (std::size_t i = 0; i <= c.size(); ++i) s += fmt::format("{} {}\n", c[i % c.size()].x(), c[i % c.size()].y());
    s += "\n";
  }
  return s;
}

std::string walk_dat(const std::vector<WalkSample>& rows) {
  std::string s =
      "# t_s com_ref_x com_ref_y com_x com_y zmp_ref_x zmp_ref_y zmp_x zmp_y left_z right_z swing_ref_z left_fz_N "
      "right_fz_N left_active right_active\n";
  const auto num = [](double x) { return std::isfinite(x) ? fmt::format("{}", x) : std::string("NaN"); };
  for (const WalkSample& r : rows)
    s += fmt::format("{} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {}\n", num(r.t_s), num(r.com_reference_m.x()),
                     num(r.com_reference_m.y()), num(r.com_m.x()), num(r.com_m.y()), num(r.zmp_reference_m.x()),
                     num(r.zmp_reference_m.y()), num(r.zmp_m.x()), num(r.zmp_m.y()), num(r.left_foot_m.z()),
                     num(r.right_foot_m.z()), num(r.swing_reference_m.z()), num(r.left_force_z_N), num(r.right_force_z_N),
                     r.left_active ? 1 : 0, r.right_active ? 1 : 0);
  return s;
}

Figure top_figure(const RunConfig& c) {
  Panel p;
  p.title = "seen from above: CoM and ZMP over the footprints";
  p.xlabel = "x [m] (world, forward)";
  p.ylabel = "y [m] (world, left)";
  p.key = "outside bottom center horizontal";
  p.commands = {"set size ratio -1", "set format x '%.2f'", "set format y '%.2f'"};
  p.series.push_back({"soles stood on (support polygons: their hulls)", "footprints.dat", "1:2", "lines",
                      "lw 1.5 lc rgb '#777777'"});
  p.series.push_back({"ZMP, plan", "walk.dat", "6:7", "lines", "lw 3 lc rgb '#9ecae1'"});
  p.series.push_back({"ZMP, measured", "walk.dat", "8:9", "lines", "lw 1 lc rgb '#d62728'"});
  p.series.push_back({"CoM, preview reference", "walk.dat", "2:3", "lines", "lw 4 lc rgb '#66bb66'"});
  p.series.push_back({"CoM, measured", "walk.dat", "4:5", "lines", "lw 1.5 lc rgb '#1f77b4'"});
  Figure fig;
  fig.width_px = 1600;
  fig.height_px = 700;
  fig.title = fmt::format("The walk ({}; {} steps of {:g} m)", describe(c), c.walk.plan.steps, c.walk.plan.step_length_m);
  fig.panels = {p};
  return fig;
}

Figure feet_figure(const RunConfig& c) {
  Panel z;
  z.title = "foot heights";
  z.xlabel = "time t [s]";
  z.ylabel = "sole frame height z [m] (world)";
  z.key = "top right";
  z.series.push_back({"swing reference", "walk.dat", "1:12", "lines", "lw 4 lc rgb '#66bb66'"});
  z.series.push_back({"left foot", "walk.dat", "1:10", "lines", "lw 1.5 lc rgb '#1f77b4'"});
  z.series.push_back({"right foot", "walk.dat", "1:11", "lines", "lw 1.5 lc rgb '#d62728'"});
  Panel f;
  f.title = "measured normal forces";
  f.xlabel = "time t [s]";
  f.ylabel = "floor's normal force on the foot [N]";
  f.key = "top right";
  f.series.push_back({"left foot", "walk.dat", "1:13", "lines", "lw 1.5 lc rgb '#1f77b4'"});
  f.series.push_back({"right foot", "walk.dat", "1:14", "lines", "lw 1.5 lc rgb '#d62728'"});
  Figure fig;
  fig.cols = 1;
  fig.rows = 2;
  fig.width_px = 1400;
  fig.height_px = 900;
  fig.title = fmt::format("The walk's feet ({})", describe(c));
  fig.panels = {z, f};
  return fig;
}

// The first step: just before lift-off, through single support, just after touch-down.
std::vector<double> step_frame_times(const RunConfig& c) {
  const auto& p = c.walk.plan;
  const double lift = p.initial_double_support_s, land = lift + p.step_duration_s - p.double_support_s;
  std::vector<double> t = {lift - 0.1};
  for (int i = 1; i <= 4; ++i) t.push_back(lift + (land - lift) * i / 5.0);
  t.push_back(land + 0.1);
  return t;
}

void render_step(const StudyOptions& o, const RunConfig& c, const std::vector<WalkSample>& rows, GaitResult& r) {
  try {
    std::vector<Eigen::VectorXd> qs;
    for (double t : r.frame_times_s) {
      RunConfig at = c;
      at.duration_s = t;  // deterministic: the full run's state at t
      RunTrace trace;
      run_simulation(at, "", &trace);
      qs.push_back(trace.final_q);
    }
    const auto robot = model::load_robot_description(o.robot.empty() ? model::default_robot_path() : o.robot);
    sim::RenderOptions ro;
    ro.width = 420;
    ro.height = 620;
    ro.azimuth_deg = 90;   // from the robot's right side, the walk going left to right
    ro.elevation_deg = -8;
    ro.distance_m = 3.0;
    // The step's middle at the CoM's height: the whole robot in each frame, the swing foot's path below.
    const double x_mid = rows.front().com_m.x() + 0.5 * c.walk.plan.step_length_m;
    ro.lookat = Eigen::Vector3d(x_mid, rows.front().com_m.y(), 0.9 * rows.front().com_m.z());
    for (const WalkSample& w : rows)
      if (w.t_s >= r.frame_times_s.front() && w.t_s <= r.frame_times_s.back() && std::isfinite(w.swing_reference_m.x()))
        ro.polyline.push_back(w.swing_reference_m);
    sim::render_png_sequence(robot, qs, ro, study_dir(o, "gait") + "/step.png");
    r.snapshot = fmt::format("{}/gait/step.png", to_string(c.scenario));
  } catch (const std::exception& e) {
    r.snapshot_error = e.what();
    fmt::print(stderr, "frugal: step snapshot skipped: {}\n", e.what());
  }
}

}  // namespace

GaitResult run_gait_study(const StudyOptions& o) {
  validate(o);
  if (o.base.scenario != Scenario::walk) throw std::invalid_argument("the gait figures need the walk's options");
  const std::string dir = study_dir(o, "gait");
  ensure_directory(dir);
  GaitResult r;
  r.reference.config = reference_config(o);
  RunTrace trace;
  r.reference.run = run_simulation(r.reference.config, dir + "/reference", &trace);
  const model::Model model = model::Model::load(o.robot.empty() ? model::default_robot_path() : o.robot);
  const std::vector<Corners> soles = footprints(trace.walk, sole_offsets(model));
  r.footprints = static_cast<int>(soles.size());
  write_text(dir + "/footprints.dat", footprints_dat(soles));
  write_text(dir + "/walk.dat", walk_dat(trace.walk));
  render_figure(top_figure(r.reference.config), dir, "top");
  render_figure(feet_figure(r.reference.config), dir, "feet");
  r.frame_times_s = step_frame_times(r.reference.config);
  if (o.render_snapshot && !trace.walk.empty()) render_step(o, r.reference.config, trace.walk, r);
  write_json(dir + "/summary.json", to_json(r));
  return r;
}

json to_json(const GaitResult& r) {
  json j = {{"study", "gait"},
            {"figures", {"walk/gait/top.png", "walk/gait/feet.png"}},
            {"reference", to_json(r.reference)},
            {"footprints", r.footprints},
            {"frame_times_s", r.frame_times_s},
            {"snapshot", r.snapshot ? json(*r.snapshot) : json(nullptr)}};
  if (!r.snapshot_error.empty()) j["snapshot_error"] = r.snapshot_error;
  return j;
}

}  // namespace frugal::experiment
