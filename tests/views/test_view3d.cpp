// 3D views: a known box's corners land on the pixels the camera model projects them to (computed here from the
// camera's parameters), presets, determinism. DISPLAY is unset.
#include <gtest/gtest.h>

#include <cstdlib>

#include "fixtures.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

using namespace fixtures;

namespace {

std::vector<Eigen::Vector3f> box_corners(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  std::vector<Eigen::Vector3f> c;
  for (int k = 0; k < 8; ++k) c.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  return c;
}

// Pinhole / orthographic projection of p for a VTK-style camera (look from position to focal point, view_up
// orthogonalised), into image pixels with (0, 0) at the top-left.
Eigen::Vector2d project(const Camera3D& cam, const Eigen::Vector3d& p, int W, int H) {
  const Eigen::Vector3d zc = (cam.position - cam.focal_point).normalized();
  const Eigen::Vector3d xc = cam.view_up.cross(zc).normalized();
  const Eigen::Vector3d yc = zc.cross(xc);
  const Eigen::Vector3d d = p - cam.position;
  if (cam.parallel) {
    const double s = (H / 2.0) / cam.parallel_scale_m;
    const Eigen::Vector3d q = p - cam.focal_point;
    return {W / 2.0 + s * xc.dot(q), H / 2.0 - s * yc.dot(q)};
  }
  const double f = (H / 2.0) / std::tan(cam.view_angle_deg * radiomap::kPi / 360.0);
  const double depth = -zc.dot(d);
  return {W / 2.0 + f * xc.dot(d) / depth, H / 2.0 - f * yc.dot(d) / depth};
}

bool is_background(const Image& img, int x, int y) {
  const int bg[3] = {28, 33, 43};  // (0.11, 0.13, 0.17) * 255
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(img.at(x, y, c)) - bg[c]) > 3) return false;
  return true;
}

void expect_corners(const Image& img, const Camera3D& cam, const std::vector<Eigen::Vector3f>& corners) {
  for (const auto& c : corners) {
    const Eigen::Vector2d px = project(cam, c.cast<double>(), img.width, img.height);
    const int u = static_cast<int>(std::floor(px.x())), v = static_cast<int>(std::floor(px.y()));
    ASSERT_TRUE(u >= 10 && v >= 10 && u < img.width - 10 && v < img.height - 10) << u << "," << v;
    EXPECT_FALSE(is_background(img, u, v)) << "corner " << c.transpose() << " expected at " << u << "," << v;
    for (auto [du, dv] : {std::pair{8, 0}, {-8, 0}, {0, 8}, {0, -8}})
      EXPECT_TRUE(is_background(img, u + du, v + dv))
          << "corner " << c.transpose() << " spills to " << u + du << "," << v + dv;
  }
}

}  // namespace

TEST(View3D, BoxCornersLandOnProjectedPixelsPerspective) {
  ::unsetenv("DISPLAY");
  SiteData site;
  site.map_cloud = box_corners({0, 0, 0}, {4, 2, 1.5});
  View3DOptions o;
  o.width = 640;
  o.height = 480;
  o.point_size_px = 9;
  o.draw_annotations = false;
  Camera3D cam;
  cam.position = {9, -7, 6};
  cam.focal_point = {2, 1, 0.75};
  cam.view_up = {0, 0, 1};
  cam.view_angle_deg = 40;
  cam.near_m = 1;
  cam.far_m = 50;
  o.camera = cam;
  const Image img = render_3d_image(site, o);
  ASSERT_EQ(img.width, 640);
  expect_corners(img, cam, site.map_cloud);
}

TEST(View3D, TopPresetIsOrthographicAndCentred) {
  SiteData site;
  site.map_cloud = box_corners({10, 20, 0}, {30, 30, 2});
  View3DOptions o;
  o.preset = CameraPreset::Top;
  o.width = 800;
  o.height = 400;
  o.point_size_px = 9;
  o.draw_annotations = false;
  Camera3D used;
  const Image img = render_3d_image(site, o, &used);
  EXPECT_TRUE(used.parallel);
  EXPECT_NEAR(used.focal_point.x(), 20.0, 1e-9);
  EXPECT_NEAR(used.focal_point.y(), 25.0, 1e-9);
  // x extent 20 m over 800 px, y extent 10 m over 400 px: both fit with the 12 % margin.
  EXPECT_NEAR(used.parallel_scale_m, 0.5 * 10.0 * 1.12, 1e-9);
  // Top and bottom corners project to the same pixel: only 4 distinct spots.
  expect_corners(img, used, site.map_cloud);
}

TEST(View3D, AnnotatedViewsAreByteIdenticalAndPresetsRender) {
  const auto dir = temp_dir("view3d");
  SiteData site;
  site.name = "box";
  for (float x = 0; x <= 20; x += 0.25f)
    for (float z = 0; z <= 3; z += 0.25f) {
      site.map_cloud.emplace_back(x, 0, z);
      site.map_cloud.emplace_back(x, 6, z);
    }
  for (int k = 0; k <= 20; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(k, 3, 1);
    site.trajectory.push_back(p);
    site.fingerprints.push_back(fingerprint(k, 3, {reading(1, -40 - 2 * k)}));
    site.fingerprints.back().stamp = k;
  }
  ApMarker ap;
  ap.mac = 1;
  ap.label = "net 00:00:00:00:00:01";
  ap.position_map = Eigen::Vector3d(0, 3, 2.5);
  site.aps.push_back(ap);
  View3DOptions o;
  o.width = 480;
  o.height = 320;
  const auto a = render_3d_view(site, o, dir + "/a.png");
  const auto b = render_3d_view(site, o, dir + "/b.png");
  EXPECT_EQ(radiomap::io::read_file(a.png_path), radiomap::io::read_file(b.png_path));
  for (auto preset : {CameraPreset::Top, CameraPreset::Follow}) {
    o.preset = preset;
    o.color = ColorBy::Rssi;
    EXPECT_NO_THROW(render_3d_view(site, o, dir + "/p.png"));
  }
  o.width = 4;
  EXPECT_THROW(render_3d_view(site, o, dir + "/small.png"), radiomap::UsageError);
}
