#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "capbench/render/geometry.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/png_io.hpp"
#include "egl_context.hpp"

namespace capbench::render {

namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
uniform mat4 u_view_projection;
uniform mat4 u_model;
out vec3 v_normal;
out vec3 v_colour;
void main() {
  gl_Position = u_view_projection * u_model * vec4(a_position, 1.0);
  // Models are rotations and uniform scales, so the model matrix turns normals too.
  v_normal = mat3(u_model) * a_normal;
  v_colour = a_colour;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_colour;
uniform int u_lit;
uniform vec3 u_light;
out vec4 frag;
void main() {
  vec3 c = v_colour;
  if (u_lit != 0) {
    // Two-sided, so meshes with inconsistent windings still shade.
    float d = abs(dot(normalize(v_normal), u_light));
    c *= 0.5 + 0.6 * d;
  }
  frag = vec4(min(c, vec3(1.0)), 1.0);
}
)";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw EglUnavailable(std::string("GL shader does not compile: ") + log);
  }
  return s;
}

// One mesh in GL buffers.
struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;  // indices
  std::size_t triangles = 0;

  void upload(const Mesh& m) {
    if (!vao) {
      glGenVertexArrays(1, &vao);
      glGenBuffers(1, &vbo);
      glGenBuffers(1, &ebo);
      glBindVertexArray(vao);
      glBindBuffer(GL_ARRAY_BUFFER, vbo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
      const auto stride = static_cast<GLsizei>(sizeof(Vertex));
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, position)));
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, normal)));
      glEnableVertexAttribArray(2);
      glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, colour)));
    }
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.vertices.size() * sizeof(Vertex)), m.vertices.data(),
                 GL_STATIC_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
                 m.indices.data(), GL_STATIC_DRAW);
    count = static_cast<GLsizei>(m.indices.size());
    triangles = m.triangle_count();
  }
  void draw() const {
    if (count == 0) return;
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  }
  void release() {
    if (!vao) return;
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteVertexArrays(1, &vao);
    vao = vbo = ebo = 0;
    count = 0;
  }
};

// Identifies a terrain by content, so a cache hit never shows stale heights.
std::uint64_t terrain_key(const Heightfield& h, double hazard_deg) {
  std::uint64_t k = 1469598103934665603ull;
  auto mix = [&k](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t q = 0; q < n; ++q) k = (k ^ b[q]) * 1099511628211ull;
  };
  const GridGeometry& g = h.geometry();
  mix(&g.origin_x, sizeof g.origin_x);
  mix(&g.origin_y, sizeof g.origin_y);
  mix(&g.resolution, sizeof g.resolution);
  mix(&g.nx, sizeof g.nx);
  mix(&g.ny, sizeof g.ny);
  mix(&hazard_deg, sizeof hazard_deg);
  mix(h.data().data(), h.data().size() * sizeof(double));
  return k;
}

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

}  // namespace

void RenderConfig::validate() const {
  auto fail = [](const std::string& field, double v, const std::string& rule) {
    std::ostringstream s;
    s << field << " = " << v << ": " << rule;
    throw InputError("<render>", field, s.str());
  };
  if (width < 1 || width > 16384) fail("width", width, "must be in [1, 16384]");
  if (height < 1 || height > 16384) fail("height", height, "must be in [1, 16384]");
  if (samples < 1 || samples > 16) fail("samples", samples, "must be in [1, 16]");
  if (terrain_triangle_budget < 2) fail("terrain_triangle_budget", terrain_triangle_budget, "must be >= 2");
  if (!(line_width > 0.0)) fail("line_width", line_width, "must be > 0");
  if (!(lift >= 0.0)) fail("lift", lift, "must be >= 0");
  if (!(arrow_length > 0.0)) fail("arrow_length", arrow_length, "must be > 0");
  if (pie_rim_segments < 8) fail("pie_rim_segments", pie_rim_segments, "must be >= 8");
}

struct Renderer::Impl {
  RenderConfig cfg;
  EglContext egl;
  EglInfo info;
  GLuint program = 0;
  GLint u_view_projection = -1, u_model = -1, u_lit = -1, u_light = -1;
  GLuint fbo_ms = 0, colour_ms = 0, depth_ms = 0;  // where drawing happens
  GLuint fbo_out = 0, colour_out = 0;              // single-sample resolve target
  int samples = 1;

  GpuMesh terrain_gpu;
  std::uint64_t terrain_cache_key = 0;
  bool terrain_cached = false;
  std::map<std::string, GpuMesh> tree_meshes;  // by file
  std::map<std::string, double> tree_mesh_height;
  GpuMesh lit, unlit;  // per-frame geometry
  std::size_t last_triangles = 0;

  explicit Impl(const RenderConfig& c) : cfg((c.validate(), c)), egl(c.platform) {
    const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    if (!r || !v) throw EglUnavailable("EGL context made current but OpenGL answers nothing (libOpenGL dispatch?)");
    info = {egl.platform(), egl.vendor(), r, v};

    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) throw EglUnavailable("GL program does not link");
    u_view_projection = glGetUniformLocation(program, "u_view_projection");
    u_model = glGetUniformLocation(program, "u_model");
    u_lit = glGetUniformLocation(program, "u_lit");
    u_light = glGetUniformLocation(program, "u_light");

    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples = std::clamp(cfg.samples, 1, std::max(1, static_cast<int>(max_samples)));

    glGenFramebuffers(1, &fbo_ms);
    glGenRenderbuffers(1, &colour_ms);
    glGenRenderbuffers(1, &depth_ms);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_ms);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, cfg.width, cfg.height);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_ms);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, cfg.width,
                                     cfg.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_ms);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_ms);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw EglUnavailable("GL framebuffer incomplete at " + std::to_string(cfg.width) + "x" +
                           std::to_string(cfg.height) + ", " + std::to_string(samples) + " samples");
    glGenFramebuffers(1, &fbo_out);
    glGenRenderbuffers(1, &colour_out);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_out);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, cfg.width, cfg.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_out);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_out);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw EglUnavailable("GL resolve framebuffer incomplete");
  }

  ~Impl() {
    // The context must be current for the deletes to reach its objects.
    try {
      egl.make_current();
    } catch (const EglUnavailable&) {
      return;
    }
    terrain_gpu.release();
    for (auto& [_, m] : tree_meshes) m.release();
    lit.release();
    unlit.release();
    glDeleteFramebuffers(1, &fbo_ms);
    glDeleteFramebuffers(1, &fbo_out);
    glDeleteRenderbuffers(1, &colour_ms);
    glDeleteRenderbuffers(1, &depth_ms);
    glDeleteRenderbuffers(1, &colour_out);
    glDeleteProgram(program);
  }

  const GpuMesh& tree_mesh(const std::string& path) {
    auto it = tree_meshes.find(path);
    if (it != tree_meshes.end()) return it->second;
    const Mesh m = load_mesh(path, cfg.tree_mesh_y_up, cfg.style);
    float zmax = 0.0f;
    for (const Vertex& v : m.vertices) zmax = std::max(zmax, v.position[2]);
    GpuMesh g;
    g.upload(m);
    tree_mesh_height[path] = zmax;
    return tree_meshes.emplace(path, g).first->second;
  }

  void set_model(const Eigen::Matrix4f& m) { glUniformMatrix4fv(u_model, 1, GL_FALSE, m.data()); }

  Image render(const Scene& scene) {
    egl.make_current();
    const Style& st = cfg.style;
    const double aspect = static_cast<double>(cfg.width) / cfg.height;
    const Heightfield* terrain = scene.terrain && !scene.terrain->empty() ? scene.terrain : nullptr;
    auto ground = [terrain](double x, double y) { return terrain ? terrain->height(x, y) : 0.0; };

    if (terrain) {
      const std::uint64_t key = terrain_key(*terrain, scene.hazard_slope_deg);
      if (!terrain_cached || key != terrain_cache_key) {
        terrain_gpu.upload(terrain_mesh(*terrain, scene.hazard_slope_deg, cfg.terrain_triangle_budget, st));
        terrain_cache_key = key;
        terrain_cached = true;
      }
    }

    // Per-frame geometry, all in world coordinates.
    Mesh lit_mesh, unlit_mesh;
    struct TreeDraw {
      const GpuMesh* mesh;
      Eigen::Matrix4f model;
    };
    std::vector<TreeDraw> mesh_trees;
    for (const Tree& t : scene.trees) {
      const double gz = ground(t.x, t.y);
      if (t.mesh.empty()) {
        add_simple_tree(lit_mesh, t, gz, st);
        continue;
      }
      const GpuMesh& gm = tree_mesh(t.mesh);
      const double mh = tree_mesh_height[t.mesh];
      const double s = t.height > 0.0 && mh > 0.0 ? t.height / mh : 1.0;
      Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
      model.block<3, 3>(0, 0) *= s;
      model.block<3, 1>(0, 3) = Eigen::Vector3d(t.x, t.y, gz - 0.1);  // sunk a little, for slopes
      mesh_trees.push_back({&gm, to_float(model)});
    }
    if (scene.robot) add_robot(lit_mesh, *scene.robot, st);

    const double spacing = 0.2;  // [m] between draped points: follows 0.1 m grids closely enough
    if (scene.executed_path.size() >= 2)
      add_ribbon(unlit_mesh, drape(scene.executed_path, terrain, spacing, cfg.lift), cfg.line_width, st.executed);
    if (scene.planned.size() >= 2) {
      std::vector<Eigen::Vector3d> pts;
      pts.reserve(scene.planned.size());
      for (const PathPose& p : scene.planned) pts.push_back(p.position);
      add_ribbon(unlit_mesh, drape(pts, terrain, spacing, cfg.lift), cfg.line_width, st.planned);
    }
    for (const PathPose& p : scene.planned) {
      if (!p.arrow) continue;
      const Eigen::Vector3d n = terrain ? terrain->normal(p.position.x(), p.position.y()) : Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d base(p.position.x(), p.position.y(), ground(p.position.x(), p.position.y()) + 1.5 * cfg.lift);
      add_arrow(unlit_mesh, base, p.yaw, n, cfg.arrow_length, 0.8 * cfg.line_width, st.arrow);
    }
    for (const Pie& pie : scene.pies) {
      Pie lifted = pie;
      lifted.centre += cfg.lift * pie.normal.normalized();
      add_pie(unlit_mesh, lifted, cfg.pie_rim_segments, st);
    }
    lit.upload(lit_mesh);
    unlit.upload(unlit_mesh);

    glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
    glViewport(0, 0, cfg.width, cfg.height);
    glClearColor(st.background[0], st.background[1], st.background[2], 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    if (samples > 1) glEnable(GL_MULTISAMPLE);

    glUseProgram(program);
    const Eigen::Matrix4f vp = to_float(scene.camera.projection(aspect) * scene.camera.view());
    glUniformMatrix4fv(u_view_projection, 1, GL_FALSE, vp.data());
    const Eigen::Vector3f light = Eigen::Vector3f(0.35f, 0.25f, 1.0f).normalized();
    glUniform3f(u_light, light.x(), light.y(), light.z());
    const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();

    glUniform1i(u_lit, 1);
    set_model(identity);
    std::size_t tris = 0;
    if (terrain) {
      terrain_gpu.draw();
      tris += terrain_gpu.triangles;
    }
    lit.draw();
    tris += lit.triangles;
    for (const TreeDraw& d : mesh_trees) {
      set_model(d.model);
      d.mesh->draw();
      tris += d.mesh->triangles;
    }
    // Overlays lie on the ground: pull them towards the eye so they win depth ties.
    glUniform1i(u_lit, 0);
    set_model(identity);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-2.0f, -8.0f);
    unlit.draw();
    tris += unlit.triangles;
    glDisable(GL_POLYGON_OFFSET_FILL);
    last_triangles = tris;

    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ms);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_out);
    glBlitFramebuffer(0, 0, cfg.width, cfg.height, 0, 0, cfg.width, cfg.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_out);
    Image img;
    img.width = cfg.width;
    img.height = cfg.height;
    img.rgb.resize(static_cast<std::size_t>(cfg.width) * cfg.height * 3);
    std::vector<std::uint8_t> rows(img.rgb.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, cfg.width, cfg.height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      std::ostringstream s;
      s << "OpenGL error 0x" << std::hex << err << " while rendering";
      throw EglUnavailable(s.str());
    }
    // GL's rows run bottom-up.
    const std::size_t row = static_cast<std::size_t>(cfg.width) * 3;
    for (int y = 0; y < cfg.height; ++y)
      std::memcpy(&img.rgb[static_cast<std::size_t>(y) * row], &rows[static_cast<std::size_t>(cfg.height - 1 - y) * row],
                  row);
    return img;
  }
};

Renderer::Renderer(const RenderConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Renderer::~Renderer() = default;
const RenderConfig& Renderer::config() const { return impl_->cfg; }
const EglInfo& Renderer::info() const { return impl_->info; }
Image Renderer::render(const Scene& scene) { return impl_->render(scene); }
std::size_t Renderer::last_triangle_count() const { return impl_->last_triangles; }
void Renderer::clear_cache() {
  impl_->egl.make_current();
  impl_->terrain_cached = false;
  for (auto& [_, m] : impl_->tree_meshes) m.release();
  impl_->tree_meshes.clear();
  impl_->tree_mesh_height.clear();
}

void write_png(const std::string& path, const Image& image) {
  write_png_rgb(path, image.width, image.height, 3, image.rgb.data());
}

}  // namespace capbench::render
