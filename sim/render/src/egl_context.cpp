#include "egl_context.hpp"

#include <EGL/eglext.h>

#include <cstring>
#include <sstream>
#include <vector>

namespace capbench::render {

namespace {

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string egl_error() {
  std::ostringstream s;
  s << "EGL error 0x" << std::hex << eglGetError();
  return s.str();
}

template <class F>
F proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

}  // namespace

EglContext::EglContext(EglPlatform which) {
  std::vector<std::string> tried;
  // Client extensions live on EGL_NO_DISPLAY; a null answer means none (EGL < 1.5
  // without EGL_EXT_client_extensions) or no EGL vendor library at all.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  const bool platform_base = get_platform_display && (has_extension(client, "EGL_EXT_platform_base") ||
                                                      has_extension(client, "EGL_KHR_platform_base"));

  if (which != EglPlatform::device) {
    if (!has_extension(client, "EGL_MESA_platform_surfaceless") || !platform_base) {
      tried.push_back("surfaceless: EGL_MESA_platform_surfaceless not offered");
    } else {
      EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      const std::string why = d == EGL_NO_DISPLAY ? "no display (" + egl_error() + ")" : open(d);
      if (why.empty()) {
        platform_ = "surfaceless";
        return;
      }
      tried.push_back("surfaceless: " + why);
    }
  }

  if (which != EglPlatform::surfaceless) {
    auto query_devices = proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    auto query_device_string = proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    const bool enumeration = has_extension(client, "EGL_EXT_device_enumeration") ||
                             has_extension(client, "EGL_EXT_device_base");
    if (!enumeration || !has_extension(client, "EGL_EXT_platform_device") || !query_devices || !platform_base) {
      tried.push_back("device: EGL_EXT_device_enumeration / EGL_EXT_platform_device not offered");
    } else {
      EGLint n = 0;
      std::vector<EGLDeviceEXT> devices;
      if (query_devices(0, nullptr, &n) && n > 0) {
        devices.resize(static_cast<std::size_t>(n));
        if (!query_devices(n, devices.data(), &n)) n = 0;
        devices.resize(static_cast<std::size_t>(n));
      }
      if (devices.empty()) tried.push_back("device: no EGL devices");
      for (std::size_t k = 0; k < devices.size(); ++k) {
        const char* dev_ext = query_device_string ? query_device_string(devices[k], EGL_EXTENSIONS) : nullptr;
        const std::string label = "device " + std::to_string(k) +
                                  (has_extension(dev_ext, "EGL_MESA_device_software") ? " (software)" : "");
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[k], nullptr);
        const std::string why = d == EGL_NO_DISPLAY ? "no display (" + egl_error() + ")" : open(d);
        if (why.empty()) {
          platform_ = label;
          return;
        }
        tried.push_back(label + ": " + why);
      }
    }
  }

  std::string msg = "no usable EGL display for offscreen OpenGL 3.3 core rendering; tried ";
  for (std::size_t k = 0; k < tried.size(); ++k) msg += (k ? "; " : "") + tried[k];
  throw EglUnavailable(msg);
}

std::string EglContext::open(EGLDisplay display) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return "eglInitialize failed (" + egl_error() + ")";
  if (!eglBindAPI(EGL_OPENGL_API)) return "desktop OpenGL not supported (" + egl_error() + ")";

  // Rendering goes to an FBO, so any config that can make a GL context will do; a
  // pbuffer-capable one also allows the fallback surface below.
  const EGLint with_pbuffer[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                 EGL_RED_SIZE,     8,               EGL_GREEN_SIZE,      8,
                                 EGL_BLUE_SIZE,    8,               EGL_NONE};
  const EGLint any_surface[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  bool pbuffer_ok = eglChooseConfig(display, with_pbuffer, &config, 1, &count) && count > 0;
  if (!pbuffer_ok && !(eglChooseConfig(display, any_surface, &config, 1, &count) && count > 0)) {
    if (!has_extension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context"))
      return "no OpenGL-renderable EGL config";
    config = EGL_NO_CONFIG_KHR;
  }

  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                3,
                                EGL_CONTEXT_MINOR_VERSION,
                                3,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
  EGLContext ctx = eglCreateContext(display, config, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) return "no OpenGL 3.3 core context (" + egl_error() + ")";

  EGLSurface surface = EGL_NO_SURFACE;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    // Without EGL_KHR_surfaceless_context a context needs some surface to be current.
    const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    if (pbuffer_ok) surface = eglCreatePbufferSurface(display, config, pb);
    if (surface == EGL_NO_SURFACE || !eglMakeCurrent(display, surface, surface, ctx)) {
      const std::string why = "context cannot be made current (" + egl_error() + ")";
      if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
      eglDestroyContext(display, ctx);
      return why;
    }
  }
  display_ = display;
  context_ = ctx;
  surface_ = surface;
  const char* vendor = eglQueryString(display, EGL_VENDOR);
  vendor_ = vendor ? vendor : "";
  return "";
}

void EglContext::make_current() const {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, surface_, surface_, context_))
    throw EglUnavailable("eglMakeCurrent failed (" + egl_error() + ")");
}

EglContext::~EglContext() {
  if (display_ == EGL_NO_DISPLAY) return;
  if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
  eglDestroyContext(display_, context_);
  // No eglTerminate: platform displays are per-process singletons, so terminating
  // would pull the display from under any other live renderer in this process.
  // EGL tears the display down at exit.
}

}  // namespace capbench::render
