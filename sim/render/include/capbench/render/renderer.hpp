#pragma once
// Offscreen OpenGL 3.3 core rendering through EGL: no window system, no X, no
// environment variables.
//
// Display: EGL_PLATFORM_SURFACELESS_MESA first (Mesa, llvmpipe or a GPU), then
// EGL_EXT_device_enumeration + EGL_PLATFORM_DEVICE_EXT (what NVIDIA's driver offers
// headless), each device in turn. Rendering goes into a framebuffer object
// (multisampled, resolved by a blit) and comes back with glReadPixels.
//
// GL entry points: the library links libOpenGL (GLVND) and calls core 3.3 functions
// directly through GL/glcorearb.h prototypes. GLVND dispatches them to the vendor of
// the current EGL context, so no loader (and no eglGetProcAddress table) is needed.
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "capbench/render/scene.hpp"

namespace capbench::render {

// No usable EGL display or context. what() is one line naming what was tried.
class EglUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Rgb = std::array<float, 3>;  // linear 0..1

// Colours of a snapshot. Lines, arrows and pies are unlit, so their pixels are
// exactly these colours (up to 8-bit rounding and antialiased edges).
struct Style {
  Rgb background{0.80f, 0.87f, 0.94f};
  Rgb terrain_flat{0.55f, 0.62f, 0.45f};     // slope 0
  Rgb terrain_steep{0.86f, 0.74f, 0.42f};    // slope just below the hazard limit
  Rgb terrain_hazard{0.80f, 0.18f, 0.14f};   // slope above the hazard limit
  Rgb executed{0.10f, 0.25f, 0.95f};         // executed path
  Rgb planned{0.95f, 0.05f, 0.05f};          // planned trajectory
  Rgb arrow{0.60f, 0.0f, 0.0f};              // planned pose arrows
  Rgb pie_ok{0.10f, 0.80f, 0.20f};           // traversable sector
  Rgb pie_bad{0.90f, 0.10f, 0.45f};          // non-traversable sector (magenta-red, unlike the path)
  Rgb pie_rim{0.15f, 0.15f, 0.15f};
  Rgb robot_body{0.95f, 0.72f, 0.10f};
  Rgb robot_wheel{0.12f, 0.12f, 0.12f};
  Rgb bark{0.42f, 0.30f, 0.18f};
  Rgb foliage{0.16f, 0.42f, 0.16f};
};

enum class EglPlatform {
  automatic,    // surfaceless, then device enumeration
  surfaceless,  // EGL_PLATFORM_SURFACELESS_MESA only
  device,       // EGL_EXT_device_enumeration only
};

struct RenderConfig {
  int width = 1280;   // [px]
  int height = 720;   // [px]
  int samples = 4;    // multisample count; 1 turns multisampling off
  EglPlatform platform = EglPlatform::automatic;
  // Level of detail: the terrain grid is decimated by an integer stride until its
  // triangle count is at most this.
  int terrain_triangle_budget = 150000;
  double line_width = 0.12;   // [m] width of the path ribbons
  double lift = 0.06;         // [m] paths, arrows and pies float this far above the ground
  double arrow_length = 0.7;  // [m]
  int pie_rim_segments = 96;  // around the whole pie
  bool tree_mesh_y_up = true; // tree meshes come Y-up from assimp (COLLADA does); turn them Z-up
  Style style;

  // Throws InputError("<render>", "<field>", rule).
  void validate() const;
};

// An 8-bit RGB image, rows from the top down.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t k = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};

// Which EGL platform and device a Renderer ended up on.
struct EglInfo {
  std::string platform;  // "surfaceless" or "device"
  std::string vendor;    // EGL_VENDOR
  std::string renderer;  // GL_RENDERER
  std::string version;   // GL_VERSION
};

class Renderer {
 public:
  // Opens the EGL display and an OpenGL 3.3 core context and allocates the
  // framebuffers. Throws EglUnavailable when no display or context works, and
  // InputError for a bad config.
  explicit Renderer(const RenderConfig& config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderConfig& config() const;
  const EglInfo& info() const;

  // Renders one snapshot. The terrain mesh is cached across calls for an unchanged
  // heightfield (by content) and hazard limit; tree meshes are cached by file.
  Image render(const Scene& scene);
  // Triangles drawn by the last render(), terrain included (for tests and benchmarks).
  std::size_t last_triangle_count() const;
  // Drops cached terrain and meshes (the next render rebuilds them).
  void clear_cache();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Renders and writes a PNG (atomically).
void write_png(const std::string& path, const Image& image);

}  // namespace capbench::render
