// Headless snapshot: EGL on Mesa's surfaceless platform (no X, no GPU needed: llvmpipe renders),
// MuJoCo's offscreen framebuffer, libpng. Everything is created and destroyed per call.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/convert.hpp"
#include "sim/sim_impl.hpp"
#include "sim/simulator.hpp"

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif

namespace frugal::sim {
namespace {

[[noreturn]] void egl_fail(const char* what) {
  char code[32];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
  throw std::runtime_error(std::string("render: ") + what + " failed (EGL error " + code +
                           "; headless rendering needs Mesa's EGL: libegl-mesa0, libgl1-mesa-dri)");
}

// An OpenGL context current on this thread without any window or pbuffer.
class EglContext {
 public:
  EglContext() {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) egl_fail("eglGetProcAddress(eglGetPlatformDisplayEXT)");
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) egl_fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) egl_fail("eglInitialize");
    initialized_ = true;
    const EGLint with_pbuffer[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                                   EGL_DEPTH_SIZE, 24, EGL_NONE};
    const EGLint any_surface[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                  EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    // MuJoCo draws into its own framebuffer object, so the config's surface type does not matter;
    // prefer a pbuffer-capable one and fall back to any OpenGL config.
    if (!eglChooseConfig(display_, with_pbuffer, &config, 1, &n) || n < 1)
      if (!eglChooseConfig(display_, any_surface, &config, 1, &n) || n < 1) egl_fail("eglChooseConfig");
    if (!eglBindAPI(EGL_OPENGL_API)) egl_fail("eglBindAPI(EGL_OPENGL_API)");
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);  // compatibility profile
    if (context_ == EGL_NO_CONTEXT) egl_fail("eglCreateContext");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) egl_fail("eglMakeCurrent (surfaceless)");
  }
  ~EglContext() {
    if (context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
    }
    if (initialized_) eglTerminate(display_);
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  bool initialized_ = false;
};

// Opened before rendering, so that a bad path fails fast.
FILE* open_for_writing(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("render: cannot open " + path + " for writing");
  return f;
}

void write_png(FILE* f, const std::string& path, int width, int height, const std::vector<unsigned char>& rgb_top_down) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw std::runtime_error("render: libpng failed writing " + path);
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int r = 0; r < height; ++r)
    png_write_row(png, const_cast<png_bytep>(rgb_top_down.data() + static_cast<size_t>(r) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error("render: error closing " + path);
}

// Segments of a polyline as thin capsules, appended to the scene (as many as it has room for).
void add_polyline(mjvScene& scene, const std::vector<Eigen::Vector3d>& points, double width_m, const float rgba[4]) {
  for (size_t i = 1; i < points.size() && scene.ngeom < scene.maxgeom; ++i) {
    const Eigen::Vector3d& a = points[i - 1];
    const Eigen::Vector3d& b = points[i];
    if ((b - a).norm() < 1e-9) continue;
    mjvGeom* g = scene.geoms + scene.ngeom;
    mjv_initGeom(g, mjGEOM_CAPSULE, nullptr, nullptr, nullptr, rgba);
    mjv_makeConnector(g, mjGEOM_CAPSULE, width_m, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
    g->category = mjCAT_DECOR;
    g->emission = 0.4f;
    ++scene.ngeom;
  }
}

}  // namespace

void render_png(const model::RobotDescription& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                const RenderOptions& options, const std::string& png_path) {
  render_png_sequence(robot, {Eigen::VectorXd(q)}, options, png_path);
}

void render_png_sequence(const model::RobotDescription& robot, const std::vector<Eigen::VectorXd>& qs,
                         const RenderOptions& options, const std::string& png_path) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw std::invalid_argument("render: width and height must be within [16, 8192] pixels");
  if (qs.empty() || static_cast<long>(qs.size()) * options.width > 32768)
    throw std::invalid_argument("render: between 1 and 32768 / width frames, got " + std::to_string(qs.size()));
  for (const auto& q : qs)
    if (!q.allFinite()) throw std::invalid_argument("render: q has a NaN or infinite entry");
  if (!(options.distance_m > 0 && std::isfinite(options.distance_m)) || !std::isfinite(options.azimuth_deg) ||
      !std::isfinite(options.elevation_deg) || !options.lookat.allFinite())
    throw std::invalid_argument(
        "render: the camera needs a finite distance > 0 m and a finite azimuth, elevation and lookat");

  struct File {
    FILE* f;
    ~File() {
      if (f) std::fclose(f);
    }
  } file{open_for_writing(png_path)};
  // A simulator knows the state layout; its model is ours to adjust for the picture.
  Simulator sim(robot);
  for (const auto& q : qs)
    if (q.size() != sim.nq())
      throw std::invalid_argument("render: q has size " + std::to_string(q.size()) + ", expected " + std::to_string(sim.nq()));
  SimImpl& s = sim.impl();
  mjModel* m = s.m;
  mjData* d = s.d;
  // The offscreen buffer is exactly one frame (software rendering pays for every sample).
  m->vis.global.offwidth = options.width;
  m->vis.global.offheight = options.height;

  EglContext egl;
  mjvScene scene;
  mjrContext context;
  mjv_defaultScene(&scene);
  mjr_defaultContext(&context);
  const int extra = static_cast<int>(options.polyline.size() + options.trace.size());
  mjv_makeScene(m, &scene, 2000 + extra);
  mjr_makeContext(m, &context, mjFONTSCALE_100);
  struct Cleanup {
    mjvScene* s;
    mjrContext* c;
    ~Cleanup() {
      mjr_freeContext(c);
      mjv_freeScene(s);
    }
  } cleanup{&scene, &context};
  mjr_setBuffer(mjFB_OFFSCREEN, &context);
  if (context.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("render: no offscreen framebuffer");

  mjvOption vopt;
  mjv_defaultOption(&vopt);
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  camera.azimuth = options.azimuth_deg;
  camera.elevation = options.elevation_deg;
  camera.distance = options.distance_m;
  for (int k = 0; k < 3; ++k) camera.lookat[k] = options.lookat[k];
  const float green[4] = {0.1f, 0.75f, 0.2f, 1.0f};
  const float orange[4] = {0.95f, 0.45f, 0.05f, 1.0f};
  const mjrRect viewport = {0, 0, options.width, options.height};
  const int total_width = options.width * static_cast<int>(qs.size());
  const size_t frame_row = static_cast<size_t>(options.width) * 3, total_row = static_cast<size_t>(total_width) * 3;
  std::vector<unsigned char> frame(frame_row * options.height), rgb(total_row * options.height);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(sim.nv());
  for (size_t i = 0; i < qs.size(); ++i) {
    to_mujoco(s.layout, qs[i], v, d->qpos, d->qvel);
    mj_forward(m, d);
    mjv_updateScene(m, d, &vopt, nullptr, &camera, mjCAT_ALL, &scene);
    add_polyline(scene, options.polyline, 0.006, green);
    add_polyline(scene, options.trace, 0.004, orange);
    mjr_render(viewport, &scene, &context);
    mjr_readPixels(frame.data(), nullptr, viewport, &context);
    // OpenGL rows start at the bottom; PNG rows at the top. Frame i is the i-th column of the picture.
    for (int r = 0; r < options.height; ++r)
      std::copy_n(frame.begin() + static_cast<long>((options.height - 1 - r) * frame_row), frame_row,
                  rgb.begin() + static_cast<long>(r * total_row + i * frame_row));
  }
  FILE* f = file.f;
  file.f = nullptr;  // write_png closes it
  write_png(f, png_path, total_width, options.height, rgb);
}

}  // namespace frugal::sim
