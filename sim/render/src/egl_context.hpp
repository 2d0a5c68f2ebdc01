#pragma once
// An EGL display and an OpenGL 3.3 core context without any surface (internal).
#include <EGL/egl.h>

#include <string>

#include "capbench/render/renderer.hpp"

namespace capbench::render {

class EglContext {
 public:
  // Tries the platforms `which` allows, in order; throws EglUnavailable naming each
  // attempt and why it failed.
  explicit EglContext(EglPlatform which);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes the context current on the calling thread; throws EglUnavailable if EGL refuses.
  void make_current() const;
  const std::string& platform() const { return platform_; }
  const std::string& vendor() const { return vendor_; }

 private:
  // Initialises `display` and creates the context on it; "" on success, else why not.
  std::string open(EGLDisplay display);

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;  // a 1x1 pbuffer only where surfaceless contexts are refused
  std::string platform_, vendor_;
};

}  // namespace capbench::render
