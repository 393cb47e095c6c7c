// Headless rendering: a PNG of the requested size with the robot in it, and the polyline overlay
// where it was asked for (green pixels appear only when a polyline is given).
#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "model/robot_description.hpp"
#include "sim/simulator.hpp"

namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
};

Image read_png(const std::string& path) {
  Image img;
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&p, path.c_str())) throw std::runtime_error("cannot read " + path);
  p.format = PNG_FORMAT_RGB;
  img.width = static_cast<int>(p.width);
  img.height = static_cast<int>(p.height);
  img.rgb.resize(PNG_IMAGE_SIZE(p));
  if (!png_image_finish_read(&p, nullptr, img.rgb.data(), 0, nullptr)) throw std::runtime_error("cannot decode " + path);
  return img;
}

int count_green(const Image& img) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const unsigned char* c = img.at(x, y);
      n += (c[1] > 120 && c[1] > c[0] + 60 && c[1] > c[2] + 60);
    }
  return n;
}

}  // namespace

TEST(Render, WritesPictureWithOverlay) {
  const auto robot = frugal::model::load_robot_description(frugal::model::default_robot_path());
  const Eigen::VectorXd q = frugal::sim::Simulator(robot).nominal_q();
  const auto dir = std::filesystem::temp_directory_path() / ("frugal_test_render_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  frugal::sim::RenderOptions options;
  options.width = 240;
  options.height = 180;
  options.azimuth_deg = 180;  // looking along +x at the robot's front
  options.elevation_deg = 0;
  options.distance_m = 3.0;
  options.lookat = Eigen::Vector3d(0, 0, 0.9);
  const std::string plain = (dir / "plain.png").string(), square = (dir / "square.png").string();
  frugal::sim::render_png(robot, q, options, plain);
  // A square beside the robot, in the camera's view plane (world y–z), well away from its body.
  options.polyline = {{0, -0.6, 0.7}, {0, -0.6, 1.2}, {0, -1.1, 1.2}, {0, -1.1, 0.7}, {0, -0.6, 0.7}};
  frugal::sim::render_png(robot, q, options, square);

  const Image a = read_png(plain), b = read_png(square);
  ASSERT_EQ(a.width, 240);
  ASSERT_EQ(a.height, 180);
  EXPECT_EQ(count_green(a), 0);
  EXPECT_GT(count_green(b), 100);
  // The green lies on the image side of the robot's right (−y: the viewer's left when facing it
  // from the front is the robot's right) and is absent from the other half.
  int left = 0, right = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      const unsigned char* c = b.at(x, y);
      if (c[1] > 120 && c[1] > c[0] + 60 && c[1] > c[2] + 60) (x < b.width / 2 ? left : right)++;
    }
  EXPECT_GT(left, 100);
  EXPECT_EQ(right, 0);
  // Not a blank picture: the top row is sky, the bottom row floor, and they differ.
  const unsigned char* top = a.at(a.width / 2, 2);
  const unsigned char* bottom = a.at(a.width / 2, a.height - 3);
  EXPECT_GT(std::abs(int(top[2]) - int(bottom[2])) + std::abs(int(top[0]) - int(bottom[0])), 20);
}

TEST(Render, RejectsBadInput) {
  const auto robot = frugal::model::load_robot_description(frugal::model::default_robot_path());
  const Eigen::VectorXd q = frugal::sim::Simulator(robot).nominal_q();
  frugal::sim::RenderOptions options;
  options.width = 4;
  EXPECT_THROW(frugal::sim::render_png(robot, q, options, (std::filesystem::temp_directory_path() / "frugal_test_render_x.png").string()), std::invalid_argument);
  options.width = 64;
  EXPECT_THROW(frugal::sim::render_png(robot, q.head(10), options, (std::filesystem::temp_directory_path() / "frugal_test_render_x.png").string()), std::invalid_argument);
  options.height = 64;
  EXPECT_THROW(frugal::sim::render_png(robot, q, options, "/nonexistent_dir/x.png"), std::runtime_error);
}
