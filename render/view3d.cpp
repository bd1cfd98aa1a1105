// 3D views with VTK through the OSMesa context: the map cloud coloured by height or RSSI, the trajectory coloured
// by the strongest RSSI, AP markers with labels, camera presets, title, colour bar, metric axes, axis marker.
#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCubeAxesActor.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::render {

CameraPreset camera_preset_from_string(const std::string& s) {
  if (s == "top") return CameraPreset::Top;
  if (s == "oblique") return CameraPreset::Oblique;
  if (s == "follow") return CameraPreset::Follow;
  throw UsageError("camera preset '" + s + "': expected top, oblique or follow");
}

ColorBy color_by_from_string(const std::string& s) {
  if (s == "height") return ColorBy::Height;
  if (s == "rssi") return ColorBy::Rssi;
  throw UsageError("colour '" + s + "': expected height or rssi");
}

namespace {

// The smallest text in a 3-D view [px] (VTK's fonts: Arial, capitals 0.716 em): 13 px keeps 9 px capitals, as the
// 2-D views' smallest text, so that the report's pages hold the views at >= 7 pt.
constexpr int kMinFontPx = 13;
constexpr double kArialCapPerEm = 0.716;

const char* preset_name(CameraPreset p) {
  return p == CameraPreset::Top ? "top" : (p == CameraPreset::Oblique ? "oblique" : "follow");
}

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300), max = Eigen::Vector3d::Constant(-1e300);
  void add(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool valid() const { return (max.array() >= min.array()).all(); }
};

/// The right-hand strip of the image the colour bar and its labels take (annotated views), as a fraction of the
/// width: the top view keeps the map out of it.
constexpr double kBarStrip = 0.14;

Camera3D preset_camera(const View3DOptions& o, const Bounds& b, const Trajectory& traj) {
  Camera3D c;
  const Eigen::Vector3d ctr = 0.5 * (b.min + b.max);
  const Eigen::Vector3d ext = (b.max - b.min).cwiseMax(Eigen::Vector3d::Constant(1.0));
  const double aspect = static_cast<double>(o.width) / o.height;
  const double radius = 0.5 * ext.norm();
  switch (o.preset) {
    case CameraPreset::Top: {
      // With annotations the map fits the image left of the colour bar's strip and is centred there.
      const double strip = o.draw_annotations ? kBarStrip : 0.0;
      c.parallel = true;
      c.parallel_scale_m = 0.5 * std::max(ext.y(), ext.x() / (aspect * (1.0 - strip))) * 1.12;
      const double visible_width_m = 2.0 * c.parallel_scale_m * aspect;
      c.focal_point = ctr + Eigen::Vector3d(0.5 * strip * visible_width_m, 0, 0);
      c.position = c.focal_point + Eigen::Vector3d(0, 0, ext.z() + radius + 10.0);
      c.view_up = Eigen::Vector3d::UnitY();
      break;
    }
    case CameraPreset::Oblique: {
      c.view_angle_deg = 30.0;
      c.focal_point = ctr;
      const double az = -60.0 * kPi / 180.0, el = 40.0 * kPi / 180.0;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double half = 0.5 * c.view_angle_deg * kPi / 180.0;
      const double dist = radius / std::sin(std::min(half, std::atan(std::tan(half) * aspect))) * 0.9;
      c.position = ctr + dist * dir;
      c.view_up = Eigen::Vector3d::UnitZ();
      break;
    }
    case CameraPreset::Follow: {
      if (traj.size() < 2) throw UsageError("view3d: the follow preset needs a trajectory");
      const double t = std::clamp(o.follow_at, 0.0, 1.0);
      const std::size_t k = static_cast<std::size_t>(std::lround(t * (traj.size() - 1)));
      const Eigen::Isometry3d& T = traj[k].T_map_robot;
      Eigen::Vector3d fwd = T.linear().col(0);
      fwd.z() = 0;
      if (fwd.norm() < 1e-6) fwd = Eigen::Vector3d::UnitX();
      fwd.normalize();
      c.view_angle_deg = 60.0;
      c.position = T.translation() - o.follow_back_m * fwd + Eigen::Vector3d(0, 0, o.follow_up_m);
      c.focal_point = T.translation() + 8.0 * fwd;
      c.view_up = Eigen::Vector3d::UnitZ();
      break;
    }
  }
  const double d = (c.position - c.focal_point).norm();
  c.near_m = std::max(0.05, (d - 2.0 * radius) * 0.5);
  c.far_m = d + 2.0 * radius + 10.0;
  if (o.preset == CameraPreset::Follow) c.near_m = 0.1;
  return c;
}

vtkSmartPointer<vtkLookupTable> viridis_lut(double lo, double hi) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetRange(lo, hi);
  for (int k = 0; k < 256; ++k) {
    const Rgb c = viridis(k / 255.0);
    lut->SetTableValue(k, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  lut->Build();
  return lut;
}

// NaN cells take the mean of their non-NaN 8-neighbours, `passes` times (so wall cells get the room's value).
void dilate(Raster& r, int passes) {
  const auto& g = r.geometry;
  for (int p = 0; p < passes; ++p) {
    std::vector<float> next = r.values;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        if (!std::isnan(r.at(i, j))) continue;
        double s = 0;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
            if (g.contains(i + di, j + dj) && !std::isnan(r.at(i + di, j + dj))) {
              s += r.at(i + di, j + dj);
              ++n;
            }
        if (n) next[g.index(i, j)] = static_cast<float>(s / n);
      }
    r.values.swap(next);
  }
}

float strongest_of(const Fingerprint& f) {
  float m = NAN;
  for (const auto& r : f.readings) m = std::isnan(m) ? r.rssi_dbm : std::max<float>(m, r.rssi_dbm);
  return m;
}

}  // namespace

namespace {
// Okabe-Ito vermillion and orange: fixed and temporary APs.
constexpr Rgb kFixedAp{213, 94, 0}, kTemporaryAp{230, 159, 0};
// The colour bar in normalised viewport coordinates: x, y (bottom-left), width, height; inside the kBarStrip.
constexpr double kBarPosition[4] = {0.895, 0.15, 0.08, 0.6};

bool show_axis_marker(const View3DOptions& o) {
  return o.draw_annotations && (o.preset != CameraPreset::Top || o.camera);
}

// The colour bar with its title (above the bar) and labels, in image pixels (y down).
cv::Rect colour_bar_box(int W, int H) {
  const int x0 = static_cast<int>(std::floor((kBarPosition[0] - 0.02) * W));
  const int y0 = std::max(
      0, static_cast<int>(std::floor((1.0 - kBarPosition[1] - kBarPosition[3]) * H)) - 2 * std::max(12, H / 55));
  const int y1 = std::min(H, static_cast<int>(std::ceil((1.0 - kBarPosition[1]) * H)) + std::max(11, H / 60));
  return {x0, y0, W - x0, y1 - y0};
}

// AP labels on the rendered image (y down), placed by the 2-D maps' LabelPlacer so that no two overlap and none
// covers an AP marker, the title, the colour bar or the axis marker. Records them in `drawn` (if any).
void label_aps(Image& img, vtkRenderer* ren, const SiteData& site, const View3DOptions& o, nlohmann::json* drawn) {
  if (img.channels != 3) return;
  cv::Mat rgb(img.height, img.width, CV_8UC3, img.pixels.data());
  const int W = img.width, H = img.height;
  detail::LabelPlacer labels(cv::Rect(4, 4, W - 8, H - 8));
  cv::Rect bar_box;
  if (o.draw_annotations) {
    const int title_h = 12 + std::max(14, H / 40) + 10 + std::max(11, H / 60) + 6;
    labels.block({0, 0, W, title_h});
    bar_box = colour_bar_box(W, H);
    labels.block(bar_box);
    if (show_axis_marker(o)) {
      const int inset = static_cast<int>(std::ceil(0.16 * W));  // the axis marker's viewport (square)
      labels.block({0, H - inset, inset, inset});
    }
  }
  struct Anchor {
    cv::Point px;
    const ApMarker* ap;
  };
  std::vector<Anchor> shown;
  std::size_t outside = 0;
  const double r_px = std::max(6, H / 90);
  for (const auto& a : site.aps) {
    ren->SetWorldPoint(a.position_map.x(), a.position_map.y(), a.position_map.z(), 1.0);
    ren->WorldToDisplay();
    const double* d = ren->GetDisplayPoint();
    // In front of the camera (display z in [0, 1]) and inside the image.
    const cv::Point p(static_cast<int>(std::lround(d[0])), static_cast<int>(std::lround(H - d[1])));
    if (!(d[2] >= 0.0 && d[2] <= 1.0) || p.x < 0 || p.y < 0 || p.x >= W || p.y >= H) {
      ++outside;
      continue;
    }
    labels.block({p.x - static_cast<int>(r_px), p.y - static_cast<int>(r_px), static_cast<int>(2 * r_px + 1),
                  static_cast<int>(2 * r_px + 1)});
    shown.push_back({p, &a});
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : shown) {
    const std::string text = detail::short_ap_label(*s.ap);
    const bool placed = labels.place(rgb, s.px, text, cv::Scalar(20, 20, 20), std::max(0.4, H / 1800.0), 140);
    list.push_back({{"mac", format_mac(s.ap->mac)},
                    {"label", text},
                    {"temporary", s.ap->temporary},
                    {"anchor_px", {s.px.x, s.px.y}},
                    {"label_drawn", placed}});
  }
  if (drawn) {
    (*drawn)["aps"] = list;
    (*drawn)["aps_outside_view"] = outside;
    (*drawn)["labels"] = labels.to_json();
  }
}

// The map points drawn: without those above the sensor band (the ceiling), when there is a trajectory.
std::vector<Eigen::Vector3f> drawn_cloud(const SiteData& site, const View3DOptions& o) {
  if (!(o.clip_above_sensor_m > 0) || site.trajectory.empty()) return site.map_cloud;
  double zmax = -1e300;
  for (const auto& p : site.trajectory) zmax = std::max(zmax, p.T_map_robot.translation().z());
  const float lim = static_cast<float>(zmax + o.clip_above_sensor_m);
  std::vector<Eigen::Vector3f> out;
  out.reserve(site.map_cloud.size());
  for (const auto& p : site.map_cloud)
    if (p.z() <= lim) out.push_back(p);
  return out;
}
}  // namespace

namespace {
Image render_3d(const SiteData& site_in, const View3DOptions& o, Camera3D* camera_used, nlohmann::json* drawn) {
  SiteData site;
  site.name = site_in.name;
  site.free_space = site_in.free_space;
  site.trajectory = site_in.trajectory;
  site.fingerprints = site_in.fingerprints;
  site.aps = site_in.aps;
  site.map_cloud = drawn_cloud(site_in, o);
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw UsageError("view3d: size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " is outside 16..8192");
  Bounds b;
  for (const auto& p : site.map_cloud) b.add(p.cast<double>());
  for (const auto& p : site.trajectory) b.add(p.T_map_robot.translation());
  if (!b.valid()) throw UsageError("view3d: nothing to draw (no map cloud and no trajectory)");

  OffscreenContext ctx(o.width, o.height);
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(0.11, 0.13, 0.17);
  ctx.window()->SetNumberOfLayers(2);
  ctx.window()->AddRenderer(ren);

  // Point colours.
  std::vector<float> scalar(site.map_cloud.size(), NAN);
  double lo = 0, hi = 1;
  std::string bar_title;
  if (o.color == ColorBy::Height) {
    lo = 1e300;
    hi = -1e300;
    for (const auto& p : site.map_cloud) {
      lo = std::min(lo, double(p.z()));
      hi = std::max(hi, double(p.z()));
    }
    // No map cloud (a Wi-Fi-only store): the survey's heights set the bar.
    if (site.map_cloud.empty())
      for (const auto& p : site.trajectory) {
        lo = std::min(lo, p.T_map_robot.translation().z());
        hi = std::max(hi, p.T_map_robot.translation().z());
      }
    if (!(lo <= hi)) lo = hi = 0.0;
    if (!(hi > lo)) hi = lo + 1.0;
    // The bar's labels are 0.1 m apart: its range is rounded outwards to them (+ 0.0: never "-0.0").
    lo = std::floor(lo * 10.0) / 10.0 + 0.0;
    hi = std::ceil(hi * 10.0) / 10.0 + 0.0;
    for (std::size_t k = 0; k < site.map_cloud.size(); ++k) scalar[k] = site.map_cloud[k].z();
    bar_title = "height z [m]";
  } else {
    lo = o.color_min_dbm;
    hi = o.color_max_dbm;
    if (site.trajectory.empty() && site.free_space.cells.empty())
      throw UsageError("view3d: RSSI colouring needs a trajectory or a free-space grid");
    FreeSpaceConfig fc;
    fc.resolution_m = o.rssi_resolution_m;
    const FreeSpaceGrid grid =
        site.free_space.cells.empty() ? free_space_from_cloud(site.map_cloud, site.trajectory, fc) : site.free_space;
    RadioLayerConfig lc;
    lc.mode = o.ap.empty() ? HeatmapMode::Strongest : HeatmapMode::Ap;
    lc.ap = o.ap;
    lc.interpolation = o.rssi_interpolation;
    RadioLayerResult layer = compute_radio_layer(grid, RadioSamples::from_fingerprints(site.fingerprints), lc);
    dilate(layer.raster, static_cast<int>(std::ceil(1.0 / grid.geometry.resolution)));
    for (std::size_t k = 0; k < site.map_cloud.size(); ++k)
      scalar[k] = layer.raster.sample(site.map_cloud[k].x(), site.map_cloud[k].y());
    bar_title = o.ap.empty() ? "strongest RSSI [dBm]" : "RSSI " + layer.ap_label + " [dBm]";
  }

  if (!site.map_cloud.empty()) {
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToFloat();
    pts->SetNumberOfPoints(static_cast<vtkIdType>(site.map_cloud.size()));
    vtkNew<vtkUnsignedCharArray> col;
    col->SetNumberOfComponents(3);
    col->SetName("colour");
    col->SetNumberOfTuples(static_cast<vtkIdType>(site.map_cloud.size()));
    vtkNew<vtkCellArray> verts;
    verts->AllocateExact(1, static_cast<vtkIdType>(site.map_cloud.size()));
    verts->InsertNextCell(static_cast<vtkIdType>(site.map_cloud.size()));
    for (std::size_t k = 0; k < site.map_cloud.size(); ++k) {
      const auto& p = site.map_cloud[k];
      pts->SetPoint(static_cast<vtkIdType>(k), p.x(), p.y(), p.z());
      const Rgb c = std::isnan(scalar[k]) ? Rgb{128, 128, 128} : viridis((scalar[k] - lo) / (hi - lo));
      const unsigned char uc[3] = {c[0], c[1], c[2]};
      col->SetTypedTuple(static_cast<vtkIdType>(k), uc);
      verts->InsertCellPoint(static_cast<vtkIdType>(k));
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetVerts(verts);
    poly->GetPointData()->SetScalars(col);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    mapper->SetColorModeToDirectScalars();
    mapper->ScalarVisibilityOn();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetPointSize(static_cast<float>(o.point_size_px));
    actor->GetProperty()->LightingOff();
    ren->AddActor(actor);
  }

  // Trajectory coloured by the strongest RSSI of the fingerprint nearest in time.
  if (o.draw_trajectory && site.trajectory.size() > 1) {
    std::vector<std::pair<double, float>> fp;  // (stamp, strongest)
    for (const auto& f : site.fingerprints) fp.push_back({f.stamp, strongest_of(f)});
    std::sort(fp.begin(), fp.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
    vtkNew<vtkPoints> pts;
    vtkNew<vtkUnsignedCharArray> col;
    col->SetNumberOfComponents(3);
    vtkNew<vtkCellArray> lines;
    lines->InsertNextCell(static_cast<vtkIdType>(site.trajectory.size()));
    for (std::size_t k = 0; k < site.trajectory.size(); ++k) {
      const Eigen::Vector3d t = site.trajectory[k].T_map_robot.translation();
      pts->InsertNextPoint(t.x(), t.y(), t.z());
      lines->InsertCellPoint(static_cast<vtkIdType>(k));
      float v = NAN;
      if (!fp.empty()) {
        const double s = site.trajectory[k].stamp;
        auto it = std::lower_bound(fp.begin(), fp.end(), s, [](const auto& a, double x) { return a.first < x; });
        if (it == fp.end() || (it != fp.begin() && s - std::prev(it)->first < it->first - s)) --it;
        v = it->second;
      }
      Rgb c = {255, 255, 255};
      if (!std::isnan(v)) c = viridis((v - o.color_min_dbm) / (o.color_max_dbm - o.color_min_dbm));
      const unsigned char uc[3] = {c[0], c[1], c[2]};
      col->InsertNextTypedTuple(uc);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetLines(lines);
    poly->GetPointData()->SetScalars(col);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    mapper->SetColorModeToDirectScalars();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetLineWidth(4.0f);
    actor->GetProperty()->LightingOff();
    ren->AddActor(actor);
  }

  // AP markers: fixed APs as vermillion spheres, temporary ones (not heard in every survey session) as orange
  // spheres; their labels are placed on the rendered image (below), so that none overlap.
  const double diag = (b.max - b.min).norm();
  if (o.draw_aps && !site.aps.empty()) {
    for (const bool temporary : {false, true}) {
      vtkNew<vtkPoints> pts;
      for (const auto& a : site.aps)
        if (a.temporary == temporary) pts->InsertNextPoint(a.position_map.x(), a.position_map.y(), a.position_map.z());
      if (pts->GetNumberOfPoints() == 0) continue;
      vtkNew<vtkPolyData> poly;
      poly->SetPoints(pts);
      vtkNew<vtkSphereSource> sphere;
      sphere->SetRadius(std::clamp(0.006 * diag, 0.2, 3.0));
      sphere->SetThetaResolution(16);
      sphere->SetPhiResolution(12);
      vtkNew<vtkGlyph3DMapper> gm;
      gm->SetInputData(poly);
      gm->SetSourceConnection(sphere->GetOutputPort());
      gm->ScalingOff();
      vtkNew<vtkActor> actor;
      actor->SetMapper(gm);
      const Rgb c = temporary ? kTemporaryAp : kFixedAp;
      actor->GetProperty()->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
      ren->AddActor(actor);
    }
  }

  const Camera3D cam = o.camera ? *o.camera : preset_camera(o, b, site.trajectory);
  vtkCamera* vc = ren->GetActiveCamera();
  vc->SetPosition(cam.position.data());
  vc->SetFocalPoint(cam.focal_point.data());
  vc->SetViewUp(cam.view_up.data());
  vc->SetViewAngle(cam.view_angle_deg);
  vc->SetParallelProjection(cam.parallel ? 1 : 0);
  vc->SetParallelScale(cam.parallel_scale_m);
  vc->SetClippingRange(cam.near_m, cam.far_m);
  if (camera_used) *camera_used = cam;

  const double xy_extent = std::max(b.max.x() - b.min.x(), b.max.y() - b.min.y());
  const bool z_labels = b.max.z() - b.min.z() >= 0.15 * xy_extent;
  if (o.draw_annotations) {
    vtkNew<vtkCubeAxesActor> axes;
    double bounds[6] = {b.min.x(), b.max.x(), b.min.y(), b.max.y(), b.min.z(), b.max.z()};
    axes->SetBounds(bounds);
    axes->SetCamera(vc);
    axes->SetXTitle("x [m]");
    axes->SetYTitle("y [m]");
    axes->SetZTitle("z [m]");
    axes->SetFlyModeToOuterEdges();
    axes->SetXLabelFormat("%.0f");
    axes->SetYLabelFormat("%.0f");
    axes->SetZLabelFormat(b.max.z() - b.min.z() < 10.0 ? "%.1f" : "%.0f");
    if (!z_labels) {  // a flat site: its z ticks would print on top of each other; the subtitle gives the range
      axes->ZAxisLabelVisibilityOff();
      axes->ZAxisTickVisibilityOff();
      axes->ZAxisMinorTickVisibilityOff();
    }
    axes->SetScreenSize(std::max<double>(kMinFontPx, o.height / 60.0));  // as the smallest text actor
    axes->SetGridLineLocation(vtkCubeAxesActor::VTK_GRID_LINES_FURTHEST);
    for (int k = 0; k < 3; ++k) {
      axes->GetTitleTextProperty(k)->SetColor(0.9, 0.9, 0.9);
      axes->GetLabelTextProperty(k)->SetColor(0.9, 0.9, 0.9);
    }
    axes->GetXAxesLinesProperty()->SetColor(0.7, 0.7, 0.7);
    axes->GetYAxesLinesProperty()->SetColor(0.7, 0.7, 0.7);
    axes->GetZAxesLinesProperty()->SetColor(0.7, 0.7, 0.7);
    if (o.preset == CameraPreset::Top && !o.camera) axes->ZAxisVisibilityOff();
    ren->AddActor(axes);

    vtkNew<vtkTextActor> title;
    const std::string t = o.title.empty() ? (site.name.empty() ? std::string("site") : site.name) + ": 3D map, " +
                                                (o.color == ColorBy::Height ? "coloured by height" : bar_title) + " (" +
                                                preset_name(o.preset) + " view)"
                                          : o.title;
    title->SetInput(t.c_str());
    title->GetTextProperty()->SetFontSize(std::max(14, o.height / 40));
    title->GetTextProperty()->SetColor(1, 1, 1);
    title->GetTextProperty()->BoldOn();
    title->SetDisplayPosition(12, o.height - 12 - std::max(14, o.height / 40));
    ren->AddActor2D(title);
    vtkNew<vtkTextActor> sub;
    std::string s = "trajectory coloured by strongest RSSI (same scale, " + detail::fmt(o.color_min_dbm, 0) + ".." +
                    detail::fmt(o.color_max_dbm, 0) + " dBm)";
    if (o.draw_aps && !site.aps.empty()) {
      const auto temporary =
          std::count_if(site.aps.begin(), site.aps.end(), [](const ApMarker& a) { return a.temporary; });
      s += "; vermillion spheres: fixed APs (" + std::to_string(site.aps.size() - temporary) + ")";
      if (temporary) s += ", orange: temporary APs (" + std::to_string(temporary) + ")";
    }
    if (!z_labels) s += "; z " + detail::fmt(b.min.z(), 1) + " .. " + detail::fmt(b.max.z(), 1) + " m";
    sub->SetInput(s.c_str());
    sub->GetTextProperty()->SetFontSize(std::max(kMinFontPx, o.height / 60));
    sub->GetTextProperty()->SetColor(0.8, 0.8, 0.8);
    sub->SetDisplayPosition(12, o.height - 22 - std::max(14, o.height / 40) - std::max(11, o.height / 60));
    ren->AddActor2D(sub);

    vtkNew<vtkScalarBarActor> bar;
    bar->SetLookupTable(viridis_lut(lo, hi));
    bar->SetTitle(bar_title.c_str());
    bar->SetNumberOfLabels(6);
    bar->SetLabelFormat(o.color == ColorBy::Height ? "%.1f" : "%.0f");
    bar->SetPosition(kBarPosition[0], kBarPosition[1]);
    bar->SetWidth(kBarPosition[2]);
    bar->SetHeight(kBarPosition[3]);
    bar->UnconstrainedFontSizeOn();
    bar->GetTitleTextProperty()->SetFontSize(std::max(kMinFontPx + 1, o.height / 55));
    bar->GetLabelTextProperty()->SetFontSize(std::max(kMinFontPx, o.height / 60));
    bar->GetTitleTextProperty()->SetColor(1, 1, 1);
    bar->GetLabelTextProperty()->SetColor(1, 1, 1);
    ren->AddActor2D(bar);

    // Axis marker (x red, y green, z blue) in the bottom-left corner, turning with the main camera (not in the top
    // view: north is up there, and the marker would sit on the map).
  }
  if (show_axis_marker(o)) {
    vtkNew<vtkRenderer> inset;
    inset->SetLayer(1);
    inset->SetViewport(0.0, 0.0, 0.16, 0.16 * o.width / o.height);
    inset->InteractiveOff();
    vtkNew<vtkAxesActor> marker;
    marker->SetTotalLength(1, 1, 1);
    marker->SetShaftTypeToCylinder();
    marker->SetCylinderRadius(0.04);
    inset->AddActor(marker);
    vtkCamera* ic = inset->GetActiveCamera();
    const Eigen::Vector3d dir = (cam.position - cam.focal_point).normalized();
    ic->SetFocalPoint(0, 0, 0);
    const Eigen::Vector3d ip = 6.0 * dir;
    ic->SetPosition(ip.data());
    ic->SetViewUp(cam.view_up.data());
    ic->SetViewAngle(30);
    ic->SetClippingRange(1, 20);
    ctx.window()->AddRenderer(inset);
  }
  Image img = ctx.render_image();
  if (drawn) {
    (*drawn)["z_axis_labels"] = z_labels;
    (*drawn)["colour_bar"] = {{"range", {lo, hi}}};
    if (o.draw_annotations) {
      const cv::Rect bb = colour_bar_box(o.width, o.height);
      (*drawn)["colour_bar"]["box_px"] = {bb.x, bb.y, bb.width, bb.height};
    }
  }
  if (o.draw_aps && !site.aps.empty()) label_aps(img, ren.Get(), site, o, drawn);
  return img;
}
}  // namespace

Image render_3d_image(const SiteData& site, const View3DOptions& o, Camera3D* camera_used) {
  return render_3d(site, o, camera_used, nullptr);
}

ViewResult render_3d_view(const SiteData& site, const View3DOptions& o, const std::string& png_path) {
  Camera3D cam;
  nlohmann::json drawn = nlohmann::json::object();
  const Image img = render_3d(site, o, &cam, &drawn);
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  Bounds b;
  for (const auto& p : site.map_cloud) b.add(p.cast<double>());
  for (const auto& p : site.trajectory) b.add(p.T_map_robot.translation());
  nlohmann::json side;
  side["site"] = site.name;
  side["drawn"] = {"map cloud (" + std::to_string(site.map_cloud.size()) + " points)"};
  if (o.draw_trajectory) side["drawn"].push_back("trajectory coloured by strongest RSSI of the nearest fingerprint");
  if (o.draw_aps) side["drawn"].push_back("estimated AP positions (" + std::to_string(site.aps.size()) + ")");
  for (auto it = drawn.begin(); it != drawn.end(); ++it) side[it.key()] = it.value();
  side["preset"] = o.camera ? "explicit" : preset_name(o.preset);
  side["camera"] = {{"position_m", {cam.position.x(), cam.position.y(), cam.position.z()}},
                    {"focal_point_m", {cam.focal_point.x(), cam.focal_point.y(), cam.focal_point.z()}},
                    {"view_up", {cam.view_up.x(), cam.view_up.y(), cam.view_up.z()}},
                    {"view_angle_deg", cam.view_angle_deg},
                    {"parallel", cam.parallel},
                    {"parallel_scale_m", cam.parallel_scale_m}};
  side["extent_m"] = {{"min", {b.min.x(), b.min.y(), b.min.z()}}, {"max", {b.max.x(), b.max.y(), b.max.z()}}};
  side["color_by"] = o.color == ColorBy::Height ? "height" : "rssi";
  side["clip_above_sensor_m"] = o.clip_above_sensor_m;
  if (o.color == ColorBy::Rssi) {
    side["interpolation"] = detail::to_json(o.rssi_interpolation);
    side["interpolation"]["resolution_m"] = o.rssi_resolution_m;
    side["ap"] = o.ap.empty() ? "strongest" : o.ap;
  }
  side["colour_scale"] = {{"type", "viridis"},
                          {"points", o.color == ColorBy::Height ? "height z [m], data range" : "RSSI [dBm]"},
                          {"trajectory_dbm", {o.color_min_dbm, o.color_max_dbm}}};
  // The smallest text: VTK's at kMinFontPx (Arial's capitals 0.716 em tall) or the labels' Hershey text.
  const int vtk_cap_px = static_cast<int>(std::floor(kArialCapPerEm * std::max(kMinFontPx, o.height / 60)));
  ViewResult r = detail::publish(bgr, side, png_path, "view3d", std::min(vtk_cap_px, detail::min_text_cap_px()));
  r.extent_min = b.min.head<2>();
  r.extent_max = b.max.head<2>();
  return r;
}

}  // namespace radiomap::render
