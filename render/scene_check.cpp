#include "radiomap/render/scene_check.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkPlaneSource.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cstdlib>

namespace radiomap::render {
namespace {

void build_scene(OffscreenContext& ctx) {
  vtkNew<vtkPlaneSource> plane;  // unit square centred at the origin in z = 0
  plane->SetOrigin(-0.5, -0.5, 0);
  plane->SetPoint1(0.5, -0.5, 0);
  plane->SetPoint2(-0.5, 0.5, 0);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(CheckScene::kSquare[0] / 255.0, CheckScene::kSquare[1] / 255.0,
                                 CheckScene::kSquare[2] / 255.0);
  actor->GetProperty()->LightingOff();
  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  renderer->SetBackground(CheckScene::kBackground[0] / 255.0, CheckScene::kBackground[1] / 255.0,
                          CheckScene::kBackground[2] / 255.0);
  vtkCamera* cam = renderer->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetParallelScale(1.0);
  cam->SetPosition(0, 0, 5);
  cam->SetFocalPoint(0, 0, 0);
  cam->SetViewUp(0, 1, 0);
  renderer->ResetCameraClippingRange();
  ctx.window()->AddRenderer(renderer);
}

bool near(const Image& img, int x, int y, const unsigned char* rgb) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(static_cast<int>(img.at(x, y, c)) - rgb[c]) > 2) return false;
  return true;
}

}  // namespace

Image render_check_image(int width, int height) {
  OffscreenContext ctx(width, height);
  build_scene(ctx);
  return ctx.render_image();
}

SceneCheckReport check_scene_pixels(const Image& img) {
  SceneCheckReport rep;
  const int width = img.width, height = img.height;
  if (width < 16 || height < 16) {
    rep.problem = "image too small to check";
    return rep;
  }
  const int cx = width / 2, cy = height / 2, q = height / 4;
  const int inside[][2] = {{cx, cy}, {cx - q + 3, cy - q + 3}, {cx + q - 3, cy + q - 3}};
  const int outside[][2] = {{2, 2}, {width - 3, height - 3}, {cx - q - 4, cy}, {cx, cy + q + 4}};
  rep.ok = true;
  for (const auto& p : inside)
    if (rep.ok && !near(img, p[0], p[1], CheckScene::kSquare)) {
      rep.ok = false;
      rep.problem = "pixel (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ") is not the square's colour";
    }
  for (const auto& p : outside)
    if (rep.ok && !near(img, p[0], p[1], CheckScene::kBackground)) {
      rep.ok = false;
      rep.problem = "pixel (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ") is not the background";
    }
  return rep;
}

SceneCheckReport render_check_scene(const std::string& png_path, int width, int height) {
  OffscreenContext ctx(width, height);
  build_scene(ctx);
  const Image img = ctx.render_image();
  SceneCheckReport rep = check_scene_pixels(img);
  rep.gl_renderer = ctx.gl_renderer();
  rep.gl_version = ctx.gl_version();
  if (!png_path.empty()) write_png(png_path, img);
  return rep;
}

}  // namespace radiomap::render
