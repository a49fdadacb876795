#pragma once
/// An EGL surfaceless OpenGL context for MuJoCo's offscreen buffer: what every offscreen renderer
/// of clearbag makes first (the trial renderer, the hand-eye calibration scene).

#include <string>

namespace clearbag::sim {

/// Opens the surfaceless display, creates an OpenGL context (8-bit RGB, 24-bit depth) and makes it
/// current; releases both on destruction. Not copyable.
class EglContext {
 public:
  /// Throws std::runtime_error prefixed with `who` ("clearbag sim renderer: ...") when the
  /// machine has no surfaceless EGL or no suitable config.
  explicit EglContext(const std::string& who);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  /// Makes this context current on the calling thread again.
  void make_current() const;

 private:
  void* display_ = nullptr;  // EGLDisplay: kept opaque so that users need no EGL header
  void* context_ = nullptr;  // EGLContext
};

}  // namespace clearbag::sim
