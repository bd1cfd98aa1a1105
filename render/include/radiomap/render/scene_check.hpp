#pragma once
/// @file scene_check.hpp
/// A scene whose pixels are known analytically, used by `radiomap doctor` to prove that off-screen rendering
/// really works on this machine (and by the tests as a fixture).
///
/// The scene: background RGB (26, 51, 77), an unlit orange (255, 128, 0) unit square centred at the origin in
/// the z = 0 plane, an orthographic camera looking down -z with parallel scale 1 (the view's half height is 1 m).
/// In a W x H image the square spans x in W/2 +- H/4 and y in H/2 +- H/4 pixels.
#include <string>

#include "radiomap/render/offscreen.hpp"

namespace radiomap::render {

struct CheckScene {
  static constexpr unsigned char kBackground[3] = {26, 51, 77};
  static constexpr unsigned char kSquare[3] = {255, 128, 0};
};

/// Renders the check scene into an Image of width x height.
Image render_check_image(int width, int height);

struct SceneCheckReport {
  bool ok = false;
  std::string problem;  ///< empty when ok
  std::string gl_renderer;
  std::string gl_version;
};

/// Compares an image of the check scene with the analytic expectation: pixels well inside the square must have
/// its colour and pixels well outside the background's (tolerance 2 per channel). Fills ok/problem only.
SceneCheckReport check_scene_pixels(const Image& image);

/// Renders the check scene, compares pixels inside and outside the square with the analytic expectation and
/// writes the image to `png_path` (unless empty). Throws radiomap::Error when no GL context can be created.
SceneCheckReport render_check_scene(const std::string& png_path, int width, int height);

}  // namespace radiomap::render
