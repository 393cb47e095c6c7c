// frugal render — a headless PNG snapshot of the robot (EGL surfaceless on Mesa), with the square
// the left hand tracks drawn in green. The README picture is `frugal render --out docs/robot.png`.
#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "experiment/io.hpp"
#include "experiment/square.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"

namespace frugal::cli {
namespace {

struct RenderArgs {
  std::string out = "robot.png", state_file, robot;
  // Framing of the README picture: front-right of the robot, the square beside its left hand.
  int width = 1200, height = 900;
  double azimuth = 162, elevation = -12, distance = 2.5;
  std::vector<double> lookat{0.1, 0.05, 0.9};
  double square_side = 0.15;
};

// A state file holds q (nq numbers, frugal convention) or only the joints (nj numbers, the base
// then stays at its nominal pose): JSON (an array, or an object with "q") or plain text numbers
// separated by spaces, commas or newlines ('#' starts a comment line).
Eigen::VectorXd read_state(const std::string& path, const model::Model& model) {
  const std::string text = experiment::read_file(path);
  std::vector<double> x;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{')) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path, e.what()));
    }
    if (j.is_object() && !j.contains("q")) throw std::runtime_error(path + ": no \"q\" field");
    const nlohmann::json& a = j.is_object() ? j.at("q") : j;
    if (!a.is_array()) throw std::runtime_error(path + ": \"q\" must be an array of numbers");
    for (const auto& e : a) {
      if (!e.is_number()) throw std::runtime_error(path + ": \"q\" must be an array of numbers");
      x.push_back(e.get<double>());
    }
  } else {
    std::istringstream lines(text);
    std::string line;
    int line_no = 0;
    while (std::getline(lines, line)) {
      ++line_no;
      if (line.find('#') != std::string::npos) line.erase(line.find('#'));
      for (char& c : line)
        if (c == ',') c = ' ';
      std::istringstream words(line);
      std::string w;
      while (words >> w) {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(w, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != w.size()) throw std::runtime_error(fmt::format("{}:{}: not a number: \"{}\"", path, line_no, w));
        x.push_back(v);
      }
    }
  }
  Eigen::VectorXd q = model.nominal_q();
  if (static_cast<int>(x.size()) == model.nq()) {
    q = Eigen::Map<const Eigen::VectorXd>(x.data(), model.nq());
    if (std::abs(q.segment<4>(3).norm() - 1) > 1e-3) throw std::runtime_error(path + ": the base quaternion q[3:7] is not of unit norm");
    q.segment<4>(3).normalize();
  } else if (static_cast<int>(x.size()) == model.nj()) {
    q.tail(model.nj()) = Eigen::Map<const Eigen::VectorXd>(x.data(), model.nj());
  } else {
    throw std::runtime_error(fmt::format("{}: {} numbers, expected nq = {} (full state) or nj = {} (joints)", path,
                                         x.size(), model.nq(), model.nj()));
  }
  if (!q.allFinite()) throw std::runtime_error(path + ": the state has a NaN or infinite entry");
  return q;
}

// A number in [lo, hi] (NaN and infinities are not): CLI::PositiveNumber lets NaN through.
CLI::Validator finite_in(double lo, double hi, const std::string& unit, bool lo_open = false) {
  const std::string range = fmt::format("{}{}, {}] {}", lo_open ? "(" : "[", lo, hi, unit);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = end != text.c_str() && *end == '\0' && (lo_open ? v > lo : v >= lo) && v <= hi;
        return ok ? "" : "'" + text + "' must be a number in " + range;
      },
      "in " + range);
}

}  // namespace

void add_render_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Headless PNG snapshot of the robot, with the left hand's square");
  cmd->add_option("--out", args->out, "PNG file to write")->capture_default_str();
  cmd->add_option("--state", args->state_file, "state file: q (nq numbers) or joints (nj), JSON or text; default: nominal posture");
  cmd->add_option("--robot", args->robot, "robot description file (default: the shipped humanoid)");
  cmd->add_option("--width", args->width, "image width [px]")->capture_default_str()->check(CLI::Range(16, 8192));
  cmd->add_option("--height", args->height, "image height [px]")->capture_default_str()->check(CLI::Range(16, 8192));
  cmd->add_option("--azimuth", args->azimuth, "camera azimuth [deg]")
      ->capture_default_str()
      ->check(finite_in(-360, 360, "deg"));
  cmd->add_option("--elevation", args->elevation, "camera elevation [deg]")
      ->capture_default_str()
      ->check(finite_in(-90, 90, "deg"));
  cmd->add_option("--distance", args->distance, "camera distance [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100, "m", true));
  cmd->add_option("--lookat", args->lookat, "camera target x y z [m, world]")
      ->expected(3)
      ->capture_default_str()
      ->check(finite_in(-100, 100, "m"));
  cmd->add_option("--square", args->square_side, "side of the hand's square [m]; 0: none")
      ->capture_default_str()
      ->check(finite_in(0, 1, "m"));
  cmd->callback([args, &action] {
    action = [args] {
      const std::string robot_path = args->robot.empty() ? model::default_robot_path() : args->robot;
      const auto model = model::Model::load(robot_path);
      const Eigen::VectorXd q = args->state_file.empty() ? model.nominal_q() : read_state(args->state_file, model);

      sim::RenderOptions options;
      options.width = args->width;
      options.height = args->height;
      options.azimuth_deg = args->azimuth;
      options.elevation_deg = args->elevation;
      options.distance_m = args->distance;
      options.lookat = Eigen::Vector3d(args->lookat[0], args->lookat[1], args->lookat[2]);
      if (args->square_side > 0) {
        // The square starts at the left hand's pose in the nominal posture, as in the experiment.
        model::Data data(model);
        compute_terms(model, data, model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
        experiment::SquareConfig square;
        square.side_m = args->square_side;
        options.polyline =
            experiment::SquareTrajectory(frame_pose(model, data, model.left_hand()), square).polyline(1);
      }
      sim::render_png(model.description(), q, options, args->out);
      fmt::print("wrote {} ({}x{})\n", args->out, args->width, args->height);
      return 0;
    };
  });
}

}  // namespace frugal::cli
