#pragma once
/// @file offscreen.hpp
/// The one off-screen OpenGL context every drawing feature renders through: OSMesa (llvmpipe) under VTK's
/// vtkGenericOpenGLRenderWindow, with no X server and DISPLAY ignored (shared/notes/offscreen-rendering.md).
///
/// Contract:
/// - Construction creates an OSMesa core-profile context (3.2+) on a width x height RGBA buffer and makes it
///   current; it throws radiomap::Error when OSMesa cannot create the context or VTK refuses it. There is no
///   silent fallback: if construction succeeds, rendering is real.
/// - Not thread-safe: one context per thread, used by the thread that created it.
/// - Every executable that links radiomap::render must be linked with ENABLE_EXPORTS (radiomap_add_render_exe
///   does it), because GLEW's GLX lookups are redirected to OSMesa by symbols defined in this library.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "radiomap/error.hpp"

class vtkRenderWindow;
class vtkRenderer;

namespace radiomap::render {

/// An RGB(A) image in row-major order, top row first.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;                  ///< 3 (RGB) or 4 (RGBA)
  std::vector<std::uint8_t> pixels;  ///< width * height * channels bytes
  /// Pixel (x, y) with (0, 0) at the top-left; channel c. Throws UsageError outside the image.
  std::uint8_t at(int x, int y, int c) const;
};

class OffscreenContext {
 public:
  /// Creates the GL context and a VTK window of `width` x `height` pixels. Throws radiomap::Error on failure.
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  int width() const;
  int height() const;
  /// The VTK render window bound to this context. Add renderers to it, then call render_image().
  vtkRenderWindow* window();
  /// Renders the window and reads the pixels back (RGB, top row first).
  Image render_image();
  /// Renders and writes a PNG. Throws IoError when the file cannot be written.
  void render_png(const std::string& path);
  /// GL_RENDERER / GL_VERSION strings of the live context (e.g. "llvmpipe", "4.5 (Core Profile) Mesa 22.3.6").
  std::string gl_renderer() const;
  std::string gl_version() const;

  struct Impl;  ///< implementation detail (OSMesa state), public only for the callbacks in offscreen.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

/// Writes an Image as PNG (deterministic bytes: no timestamps, fixed compression). Throws IoError.
void write_png(const std::string& path, const Image& image);
/// Reads a PNG into an Image (RGB). Throws InputError.
Image read_png(const std::string& path);

}  // namespace radiomap::render
