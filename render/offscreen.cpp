#include "radiomap/render/offscreen.hpp"

#include <GL/osmesa.h>
#include <vtkCallbackCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkPointData.h>
#include <vtkRendererCollection.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "png_codec.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"

// ---- GLEW shim (shared/notes/offscreen-rendering.md) -----------------------------------------------------------
// Debian's GLEW ends glewInit() with glxewInit(), which fails without an X display, and it fetches entry points
// with glXGetProcAddressARB, which returns glvnd stubs that go nowhere without a GLX context. Defining these in
// the executable (exported, see ENABLE_EXPORTS) makes GLEW bind to them, and they forward to OSMesa.
extern "C" {
typedef void (*radiomap_glproc)(void);
__attribute__((visibility("default"))) unsigned int glxewInit(void) { return 0; /* GLEW_OK */ }
__attribute__((visibility("default"))) radiomap_glproc glXGetProcAddressARB(const unsigned char* name) {
  return reinterpret_cast<radiomap_glproc>(OSMesaGetProcAddress(reinterpret_cast<const char*>(name)));
}
__attribute__((visibility("default"))) radiomap_glproc glXGetProcAddress(const unsigned char* name) {
  return reinterpret_cast<radiomap_glproc>(OSMesaGetProcAddress(reinterpret_cast<const char*>(name)));
}
}

namespace radiomap::render {

std::uint8_t Image::at(int x, int y, int c) const {
  if (x < 0 || y < 0 || x >= width || y >= height || c < 0 || c >= channels)
    throw UsageError("Image::at(" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(c) +
                     ") outside a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                     std::to_string(channels) + " image");
  return pixels[(static_cast<std::size_t>(y) * width + x) * channels + c];
}

struct OffscreenContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  int width = 0;
  int height = 0;

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw Error("OffscreenContext: OSMesaMakeCurrent failed");
  }
};

namespace {
void make_current_cb(vtkObject*, unsigned long, void* client, void*) {
  static_cast<OffscreenContext::Impl*>(client)->make_current();
}
void is_current_cb(vtkObject*, unsigned long, void* client, void* call) {
  auto* impl = static_cast<OffscreenContext::Impl*>(client);
  *static_cast<bool*>(call) = OSMesaGetCurrentContext() == impl->ctx;
}
void supports_gl_cb(vtkObject*, unsigned long, void*, void* call) { *static_cast<bool*>(call) = true; }
void is_direct_cb(vtkObject*, unsigned long, void*, void* call) { *static_cast<bool*>(call) = true; }
}  // namespace

OffscreenContext::OffscreenContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw UsageError("OffscreenContext: size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is outside 1..16384");
  impl_->width = width;
  impl_->height = height;
  // attribute, value pairs
  // clang-format off
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                         OSMESA_DEPTH_BITS, 24,
                         OSMESA_STENCIL_BITS, 8,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 2,
                         0};
  // clang-format on
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw Error("OffscreenContext: OSMesaCreateContextAttribs failed (no OSMesa core profile 3.2)");
  impl_->buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  impl_->make_current();

  impl_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  auto hook = [this](unsigned long event, void (*fn)(vtkObject*, unsigned long, void*, void*)) {
    vtkNew<vtkCallbackCommand> cb;
    cb->SetCallback(fn);
    cb->SetClientData(impl_.get());
    impl_->window->AddObserver(event, cb);
  };
  hook(vtkCommand::WindowMakeCurrentEvent, make_current_cb);
  hook(vtkCommand::WindowIsCurrentEvent, is_current_cb);
  hook(vtkCommand::WindowSupportsOpenGLEvent, supports_gl_cb);
  hook(vtkCommand::WindowIsDirectEvent, is_direct_cb);
  impl_->window->SetSize(width, height);
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetMultiSamples(0);
  impl_->window->SetIsCurrent(true);
  impl_->window->SetReadyForRendering(true);
  impl_->window->SetOwnContext(false);
  if (!impl_->window->InitializeFromCurrentContext())
    throw Error("OffscreenContext: VTK refused the OSMesa context (GLEW/OpenGL 3.2 initialisation failed)");
}

OffscreenContext::~OffscreenContext() {
  if (!impl_) return;
  if (impl_->window) {
    impl_->make_current();
    impl_->window->Finalize();
    impl_->window = nullptr;
  }
  if (impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

int OffscreenContext::width() const { return impl_->width; }
int OffscreenContext::height() const { return impl_->height; }
vtkRenderWindow* OffscreenContext::window() { return impl_->window; }

Image OffscreenContext::render_image() {
  impl_->make_current();
  impl_->window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(impl_->window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetScalars());
  if (!scalars || dims[0] != impl_->width || dims[1] != impl_->height)
    throw Error("OffscreenContext: reading the rendered pixels back failed");
  Image out;
  out.width = dims[0];
  out.height = dims[1];
  out.channels = 3;
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const int nc = scalars->GetNumberOfComponents();
  // VTK images are bottom row first; Image is top row first.
  for (int y = 0; y < out.height; ++y) {
    const int src_row = out.height - 1 - y;
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.pixels[(static_cast<std::size_t>(y) * out.width + x) * 3 + c] =
            scalars->GetValue((static_cast<vtkIdType>(src_row) * out.width + x) * nc + c);
  }
  return out;
}

void OffscreenContext::render_png(const std::string& path) { write_png(path, render_image()); }

std::string OffscreenContext::gl_renderer() const {
  impl_->make_current();
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s ? s : "";
}
std::string OffscreenContext::gl_version() const {
  impl_->make_current();
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return s ? s : "";
}

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 || (image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * image.channels)
    throw UsageError("write_png: inconsistent image for " + path);
  const std::size_t stride = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels);
  io::write_file(path, detail::encode_png(image.pixels.data(), image.width, image.height, image.channels, stride,
                                          /*bgr=*/false, 6));
}

Image read_png(const std::string& path) {
  const detail::DecodedPng d = detail::read_png_rgb(path);
  Image out;
  out.width = d.width;
  out.height = d.height;
  out.channels = 3;
  out.pixels.assign(d.rgb.begin(), d.rgb.end());
  return out;
}

}  // namespace radiomap::render
