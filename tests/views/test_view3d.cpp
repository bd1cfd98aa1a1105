// 3D views: a known box's corners land on the pixels the camera model projects them to (computed here from the
// camera's parameters), presets, determinism. DISPLAY is unset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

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

// ---- What a reader sees in the 3-D view (issue 14): readable AP labels, fixed vs temporary, the map clear of the
// colour bar, no crowded z ticks, no "-0.0".

namespace {

/// A 60 m x 2.4 m corridor (walls of points up to 2.5 m), walked along its centre line, with `aps` APs every 2 m
/// along it (every third one temporary): their labels cannot all sit beside their markers.
SiteData corridor_with_aps(int aps) {
  SiteData site;
  site.name = "corridor";
  for (float x = 0; x <= 60; x += 0.2f)
    for (float z = 0; z <= 2.5f; z += 0.25f) {
      site.map_cloud.emplace_back(x, 0, z);
      site.map_cloud.emplace_back(x, 2.4f, z);
    }
  for (int k = 0; k <= 60; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(k, 1.2, 0.5);
    site.trajectory.push_back(p);
    site.fingerprints.push_back(fingerprint(k, 1.2, {reading(1, -40 - k % 30)}));
    site.fingerprints.back().stamp = k;
  }
  for (int i = 0; i < aps; ++i) {
    ApMarker a;
    a.mac = 0x024c54000000ULL + static_cast<Mac>(i + 1);
    a.label = (i % 2 ? "eduroam " : "itu-guest ") + radiomap::format_mac(a.mac);
    a.position_map = Eigen::Vector3d(1.0 + 2.0 * i, 1.2, 2.3);
    a.temporary = i % 3 == 2;
    site.aps.push_back(a);
  }
  return site;
}

bool overlap(const nlohmann::json& a, const nlohmann::json& b) {
  const int ax = a[0], ay = a[1], aw = a[2], ah = a[3], bx = b[0], by = b[1], bw = b[2], bh = b[3];
  return ax < bx + bw && bx < ax + aw && ay < by + bh && by < ay + ah;
}

}  // namespace

TEST(View3D, ApLabelsNeverOverlapEachOtherTheColourBarOrTheTitle) {
  const auto dir = temp_dir("view3d_labels");
  const SiteData site = corridor_with_aps(30);
  View3DOptions o;  // the default oblique view, 1280 x 720, annotated
  const ViewResult r = render_3d_view(site, o, dir + "/labels.png");
  const auto side = nlohmann::json::parse(r.sidecar_json);
  const auto& placed = side.at("labels").at("placed");
  const auto& bar = side.at("colour_bar").at("box_px");
  ASSERT_GE(placed.size(), 10u) << side.dump();
  // Every AP in view is either labelled or counted hidden; none is silently lost.
  std::size_t in_view = side.at("aps").size(), drawn = 0;
  for (const auto& a : side.at("aps")) drawn += a.at("label_drawn").get<bool>();
  EXPECT_EQ(in_view + side.at("aps_outside_view").get<std::size_t>(), site.aps.size());
  EXPECT_EQ(drawn, placed.size());
  EXPECT_EQ(drawn + side.at("labels").at("hidden").get<std::size_t>(), in_view);
  const int title_h = 12 + std::max(14, o.height / 40) + 10 + std::max(11, o.height / 60);
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const auto& bi = placed[i].at("box_px");
    EXPECT_GE(bi[0].get<int>(), 0);
    EXPECT_LE(bi[0].get<int>() + bi[2].get<int>(), o.width);
    EXPECT_GE(bi[1].get<int>(), title_h) << "label under the title: " << placed[i].dump();
    EXPECT_LE(bi[1].get<int>() + bi[3].get<int>(), o.height);
    EXPECT_FALSE(overlap(bi, bar)) << "label on the colour bar: " << placed[i].dump();
    for (std::size_t j = i + 1; j < placed.size(); ++j)
      EXPECT_FALSE(overlap(bi, placed[j].at("box_px"))) << placed[i].dump() << " vs " << placed[j].dump();
  }
}

// Where the view puts an AP (its anchor, which the camera model of this file reproduces), the marker's colour:
// Okabe-Ito vermillion for a fixed AP, orange for a temporary one.
TEST(View3D, FixedAndTemporaryApsAreToldApartWhereTheCameraProjectsThem) {
  const auto dir = temp_dir("view3d_temp");
  SiteData site = corridor_with_aps(3);  // APs at x = 1, 3, 5; the third (x = 5) temporary
  View3DOptions o;
  o.width = 800;
  o.height = 600;
  o.draw_annotations = false;
  Camera3D cam;
  cam.position = {3, -6, 8};
  cam.focal_point = {3, 1.2, 1};
  cam.view_up = {0, 0, 1};
  cam.view_angle_deg = 40;
  cam.near_m = 1;
  cam.far_m = 60;
  o.camera = cam;
  Camera3D used;
  const Image img = render_3d_image(site, o, &used);
  for (const auto& a : site.aps) {
    const Eigen::Vector2d px = project(used, a.position_map, img.width, img.height);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    const int r = img.at(u, v, 0), g = img.at(u, v, 1), b = img.at(u, v, 2);
    if (a.temporary) {
      EXPECT_GT(r, 190) << "temporary AP at " << u << "," << v;
      EXPECT_GT(g, 130) << "temporary AP at " << u << "," << v << ": " << r << " " << g << " " << b;
      EXPECT_LT(b, 50);
    } else {
      EXPECT_GT(r, 170) << "fixed AP at " << u << "," << v;
      EXPECT_LT(g, 110) << "fixed AP at " << u << "," << v << ": " << r << " " << g << " " << b;
      EXPECT_LT(b, 50);
    }
  }
}

// The top view with annotations keeps the map left of the colour bar: the map's corners, projected by this file's
// camera model with the camera the view used, land on drawn (non-background) pixels left of the bar's box.
TEST(View3D, TopViewKeepsTheMapLeftOfTheColourBar) {
  const auto dir = temp_dir("view3d_top");
  SiteData site;
  site.name = "hall";
  site.map_cloud = box_corners({0, 0, 0}, {80, 20, 2});  // wider than the image's aspect: fills the width
  View3DOptions o;
  o.preset = CameraPreset::Top;
  o.width = 1000;
  o.height = 500;
  o.point_size_px = 9;
  o.draw_aps = false;
  Camera3D used;
  const Image img = render_3d_image(site, o, &used);
  const ViewResult r = render_3d_view(site, o, dir + "/top.png");
  const auto bar = nlohmann::json::parse(r.sidecar_json).at("colour_bar").at("box_px");
  for (const auto& c : site.map_cloud) {
    const Eigen::Vector2d px = project(used, c.cast<double>(), img.width, img.height);
    EXPECT_LT(px.x() + 5, bar[0].get<double>()) << "corner " << c.transpose() << " under the colour bar";
    EXPECT_GT(px.x(), 5.0);
    EXPECT_FALSE(is_background(img, static_cast<int>(std::floor(px.x())), static_cast<int>(std::floor(px.y()))))
        << "corner " << c.transpose() << " not drawn where projected";
  }
}

TEST(View3D, AFlatSiteHasNoZTickLabelsAndTheHeightBarNeverReadsMinusZero) {
  const auto dir = temp_dir("view3d_flat");
  SiteData flat = corridor_with_aps(0);
  flat.map_cloud.emplace_back(0.0f, 0.0f, -0.0f);
  View3DOptions o;
  auto side = nlohmann::json::parse(render_3d_view(flat, o, dir + "/flat.png").sidecar_json);
  EXPECT_FALSE(side.at("z_axis_labels").get<bool>());  // 2.5 m of height over 60 m
  const double lo = side.at("colour_bar").at("range")[0], hi = side.at("colour_bar").at("range")[1];
  EXPECT_EQ(lo, 0.0);
  EXPECT_FALSE(std::signbit(lo));
  EXPECT_DOUBLE_EQ(hi, 1.5);  // the points drawn: up to the walk's height (0.5 m) + clip_above_sensor_m (1 m)
  SiteData tall;
  tall.map_cloud = box_corners({0, 0, -0.04f}, {20, 10, 8});
  side = nlohmann::json::parse(render_3d_view(tall, o, dir + "/tall.png").sidecar_json);
  EXPECT_TRUE(side.at("z_axis_labels").get<bool>());
  EXPECT_DOUBLE_EQ(side.at("colour_bar").at("range")[0].get<double>(), -0.1);  // rounded outwards to 0.1 m
}
