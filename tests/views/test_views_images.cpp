// The PNG views: pixel values decoded through the inverse colour map against the analytic model, sidecars,
// byte-identical outputs, the engine's JSON documents and their errors.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "fixtures.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/render/colormap.hpp"

using namespace fixtures;
using nlohmann::json;

namespace {
const Mac kAp = 0x024f1a000007ULL;
const Eigen::Vector2d kApPos(10.0, 6.0);

SiteData empty_room_site() {
  SiteData s;
  s.name = "room";
  s.free_space = room(20, 12, 0.25);
  s.fingerprints = grid_survey(0.5, 0.5, 19.5, 11.5, 1.0, kApPos);
  for (int k = 0; k <= 19; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(0.5 + k, 0.5, 0);
    s.trajectory.push_back(p);
  }
  return s;
}

json read_json(const std::string& path) { return json::parse(radiomap::io::read_file(path)); }

std::string bytes(const std::string& path) { return radiomap::io::read_file(path); }

// Image pixel of map point (x, y) from the sidecar's pixel transform.
std::pair<int, int> pixel_of(const json& side, double x, double y) {
  const auto& t = side["pixel_transform"];
  const double ppm = t["px_per_m"];
  const double u = t["panel_px"][0].get<double>() + (x - side["extent_m"]["min"][0].get<double>()) * ppm;
  const double v = t["panel_px"][1].get<double>() + (side["extent_m"]["max"][1].get<double>() - y) * ppm;
  return {static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v))};
}

Rgb rgb_at(const Image& img, int x, int y) { return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)}; }
}  // namespace

TEST(HeatmapImage, SingleApPixelsDecodeToTheModel) {
  const auto dir = temp_dir("heatmap_px");
  SiteData site = empty_room_site();
  HeatmapOptions o;
  o.layer.mode = HeatmapMode::Ap;
  o.layer.ap = format_mac(kAp);
  o.style.draw_trajectory = false;
  o.style.draw_fingerprints = false;
  const auto r = render_heatmap(site, o, dir + "/ap.png");
  ASSERT_TRUE(std::filesystem::exists(r.png_path));
  const json side = read_json(r.sidecar_path);
  EXPECT_EQ(side["kind"], "heatmap");
  EXPECT_EQ(side["interpolation"]["method"], "idw");
  EXPECT_EQ(side["colour_scale"]["min"], o.color_min_dbm);
  const Image img = read_png(r.png_path);
  for (auto [x, y] : {std::pair{14.0, 9.0}, {4.0, 3.0}, {16.0, 2.0}, {10.0, 10.0}, {13.0, 6.0}}) {
    const auto [u, v] = pixel_of(side, x, y);
    const double decoded = viridis_inverse(rgb_at(img, u, v), o.color_min_dbm, o.color_max_dbm);
    const double model = log_distance((Eigen::Vector2d(x, y) - kApPos).norm());
    EXPECT_NEAR(decoded, model, 2.0 + 0.25) << "(" << x << ", " << y << ") pixel " << u << "," << v;
  }
  // Outside the room (the occupied border) the pixel is the wall colour, not a heatmap colour.
  const auto [u, v] = pixel_of(side, -0.1, 5.0);
  EXPECT_EQ(rgb_at(img, u, v), MapColours::kOccupied);
}

TEST(HeatmapImage, WallKeepsTheFarSideUninterpolated) {
  const auto dir = temp_dir("heatmap_wall");
  SiteData site;
  site.free_space = room(20, 10, 0.25);
  site.free_space.fill_rect(9.8, 0, 10.2, 10, CellState::Occupied);
  for (double y = 0.5; y < 10; y += 1.0)
    for (double x = 0.5; x < 10; x += 1.0) site.fingerprints.push_back(fingerprint(x, y, {reading(kAp, -50)}));
  HeatmapOptions o;
  o.style.draw_fingerprints = false;
  const auto r = render_heatmap(site, o, dir + "/wall.png");
  const json side = read_json(r.sidecar_path);
  const Image img = read_png(r.png_path);
  const auto [u1, v1] = pixel_of(side, 12.0, 5.0);
  EXPECT_EQ(rgb_at(img, u1, v1), MapColours::kFree);  // free but not interpolated
  const auto [u0, v0] = pixel_of(side, 8.0, 5.0);
  EXPECT_NEAR(viridis_inverse(rgb_at(img, u0, v0), o.color_min_dbm, o.color_max_dbm), -50.0, 0.5);
}

TEST(HeatmapImage, ByteIdenticalForTheSameInputs) {
  const auto dir = temp_dir("heatmap_det");
  SiteData site = empty_room_site();
  for (auto method : {InterpolationMethod::Idw, InterpolationMethod::Gp}) {
    HeatmapOptions o;
    o.layer.interpolation.method = method;
    const auto a = render_heatmap(site, o, dir + "/a.png");
    const auto b = render_heatmap(site, o, dir + "/b.png");
    EXPECT_EQ(bytes(a.png_path), bytes(b.png_path));
    json ja = read_json(a.sidecar_path), jb = read_json(b.sidecar_path);
    ja["image"].erase("file");
    jb["image"].erase("file");
    EXPECT_EQ(ja, jb);
  }
  // No temporary file is left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
}

TEST(HeatmapImage, CoverageAndCountModesAndSidecarParameters) {
  const auto dir = temp_dir("heatmap_modes");
  SiteData site = empty_room_site();
  HeatmapOptions o;
  o.layer.mode = HeatmapMode::Coverage;
  o.layer.threshold_dbm = -67;
  o.layer.interpolation.method = InterpolationMethod::Gp;
  o.style.draw_trajectory = o.style.draw_fingerprints = false;
  const auto r = render_heatmap(site, o, dir + "/cov.png");
  const json side = read_json(r.sidecar_path);
  EXPECT_EQ(side["interpolation"]["method"], "gp");
  EXPECT_EQ(side["interpolation"]["gp_length_scale_m"], o.layer.interpolation.gp_length_scale_m);
  EXPECT_EQ(side["layer"]["threshold_dbm"], -67.0);
  const Image img = read_png(r.png_path);
  // Model: -40 - 25 log10(d) >= -67  <=>  d <= 10^(27/25) = 12.0 m. (12, 6) is 2 m away: covered; (19.5, 11.5)
  // is 11 m away: covered; nothing in the room is farther than 12 m... so use a stricter threshold below.
  auto [u, v] = pixel_of(side, 12.0, 6.0);
  EXPECT_EQ(rgb_at(img, u, v), MapColours::kCovered);
  o.layer.threshold_dbm = -60;  // d <= 10^(20/25) = 6.3 m
  const auto r2 = render_heatmap(site, o, dir + "/cov60.png");
  const Image img2 = read_png(r2.png_path);
  std::tie(u, v) = pixel_of(read_json(r2.sidecar_path), 12.0, 6.0);
  EXPECT_EQ(rgb_at(img2, u, v), MapColours::kCovered);
  std::tie(u, v) = pixel_of(read_json(r2.sidecar_path), 19.0, 11.0);  // 10.3 m
  EXPECT_EQ(rgb_at(img2, u, v), MapColours::kNotCovered);
  EXPECT_THROW(render_heatmap(site, o, dir + "/bad.jpg"), radiomap::UsageError);
}

TEST(GapsImage, SidecarListsTheGapWithItsArea) {
  const auto dir = temp_dir("gaps");
  SiteData site;
  site.name = "hall";
  site.free_space = room(30, 10, 0.1);
  // Fingerprints every 0.5 m for x < 20 and a dense column at x = 19.95; none beyond: the gap is the free space
  // farther than 1.95 m from x = 19.95, i.e. x in [21.9, 30]: 8.1 m x 10 m.
  for (double y = 0.25; y < 10; y += 0.5)
    for (double x = 0.25; x < 20; x += 0.5) site.fingerprints.push_back(fingerprint(x, y, {reading(kAp, -50)}));
  for (double y = 0.05; y < 10; y += 0.1) site.fingerprints.push_back(fingerprint(19.95, y, {reading(kAp, -50)}));
  GapOptions o;
  o.gaps.max_fingerprint_distance_m = 1.95;
  o.gaps.min_rssi_dbm = NAN;
  const auto r = render_coverage_gaps(site, o, dir + "/gaps.png");
  const json side = read_json(r.sidecar_path);
  ASSERT_EQ(side["gaps"].size(), 1u);
  const double expected = (30.0 - 19.95 - 1.95) * 10.0;
  EXPECT_NEAR(side["gaps"][0]["area_m2"].get<double>(), expected, 0.05 * expected);
  EXPECT_NEAR(side["gaps"][0]["centroid_m"][0].get<double>(), 25.95, 0.1);
  EXPECT_NEAR(side["gaps"][0]["bbox_m"]["min"][0].get<double>(), 21.9, 0.11);
  EXPECT_NEAR(side["gaps"][0]["bbox_m"]["max"][0].get<double>(), 30.0, 0.2);
  const Image img = read_png(r.png_path);
  // Fingerprint-free: the gap is "not measured" (its colour, or its hatch), not "weak".
  EXPECT_EQ(side["gaps"][0]["reason"], "not measured");
  EXPECT_NEAR(side["gaps"][0]["area_by_reason_m2"]["not_measured"].get<double>(), expected, 0.05 * expected);
  const auto [u, v] = pixel_of(side, 27.0, 2.0);
  const Rgb px = rgb_at(img, u, v);
  const Rgb fill = {side["colour_scale"]["not_measured_rgb"][0], side["colour_scale"]["not_measured_rgb"][1],
                    side["colour_scale"]["not_measured_rgb"][2]};
  const Rgb hatch = {side["colour_scale"]["not_measured_hatch_rgb"][0],
                     side["colour_scale"]["not_measured_hatch_rgb"][1],
                     side["colour_scale"]["not_measured_hatch_rgb"][2]};
  EXPECT_TRUE(px == fill || px == hatch) << int(px[0]) << "," << int(px[1]) << "," << int(px[2]);
}

namespace {
const char* kQuery = R"({
  "gt_position": [5.0, 3.0, 0.0],
  "lidar_candidates": [{"keyframe": 3, "position": [5.5, 3.0, 0.0], "score": 0.9},
                       {"keyframe": 9, "position": [15.0, 8.0, 0.0], "score": 0.5}],
  "wifi_candidates": [{"fingerprint": 2, "position": [4.0, 2.5, 0.0], "score": 12.0}],
  "fused": {"position": [5.5, 3.0, 0.0], "branch": "intersection", "reason": "both confident", "correct": true},
  "registration": {"T_map_robot": [1,0,0,5.2, 0,1,0,3.1, 0,0,1,0, 0,0,0,1], "converged": true, "fitness": 0.04}
})";
}

TEST(OverlayImage, DrawsTheQueryAndRecordsIt) {
  const auto dir = temp_dir("overlay");
  SiteData site = empty_room_site();
  OverlayOptions o;
  o.margin_m = 0;
  const auto r = render_query_overlay(site, kQuery, dir + "/q.png", o);
  const json side = read_json(r.sidecar_path);
  EXPECT_EQ(side["query"]["branch"], "intersection");
  EXPECT_EQ(side["query"]["lidar_drawn"], 2);
  EXPECT_EQ(side["query"]["correct"], true);
  const Image img = read_png(r.png_path);
  // The fused star (Okabe-Ito bluish green) covers the pixel of its position.
  const auto [u, v] = pixel_of(side, 5.5, 3.0);
  EXPECT_EQ(rgb_at(img, u, v), (Rgb{0, 158, 115}));
  // Without a check verdict, the title states the place verdict.
  EXPECT_NE(side["verdict"]["title"].get<std::string>().find("(correct)"), std::string::npos) << side["verdict"];
  EXPECT_FALSE(side["verdict"]["failed"].get<bool>());
  // A malformed document names the field.
  try {
    render_query_overlay(site, R"({"fused": {"position": [1, "a", 0]}})", dir + "/bad.png", o);
    FAIL() << "no error";
  } catch (const radiomap::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fused.position[1]"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.png"));
  EXPECT_THROW(render_query_overlay(site, R"({"lidar_candidates": []})", dir + "/bad.png", o), radiomap::InputError);
}

namespace {
std::string eval_doc() {
  json e;
  for (const char* m : {"lidar", "wifi", "fused"}) {
    json rec = json::array(), err = json::array();
    const double base = std::string(m) == "fused" ? 0.9 : (std::string(m) == "lidar" ? 0.8 : 0.7);
    for (int n = 1; n <= 25; ++n) rec.push_back(std::min(1.0, base + 0.004 * n));
    for (int k = 1; k <= 10; ++k)
      err.push_back({{"rank", k}, {"mean", 2.0 * k}, {"std", 1.0}, {"min", 0.5}, {"max", 3.0 * k}});
    e["modes"][m] = {{"recall_at", rec}, {"rank_error", err}};
  }
  e["queries"] = json::array();
  for (int k = 0; k < 10; ++k)
    e["queries"].push_back({{"gt_position", {1.0 + 2 * k, 6.0, 0.0}},
                            {"fused", {{"position", {1.0 + 2 * k, 6.0, 0.0}}, {"correct", k % 3 != 0}}}});
  return e.dump();
}
}  // namespace

TEST(EvalImages, TrajectoryRecallAndErrorCharts) {
  const auto dir = temp_dir("eval");
  std::ofstream(dir + "/eval.json") << eval_doc();
  SiteData site = empty_room_site();
  const auto t = render_eval_trajectory(site, dir + "/eval.json", dir + "/traj.png");
  const json ts = read_json(t.sidecar_path);
  EXPECT_EQ(ts["queries"]["good"], 6);
  EXPECT_EQ(ts["queries"]["bad"], 4);
  const Image ti = read_png(t.png_path);
  auto [u, v] = pixel_of(ts, 3.0, 6.0);  // query 1: correct (bluish-green circle)
  EXPECT_EQ(rgb_at(ti, u, v), (Rgb{0, 158, 115}));
  std::tie(u, v) = pixel_of(ts, 7.0, 6.0);  // query 3: wrong (vermillion X)
  EXPECT_EQ(rgb_at(ti, u, v), (Rgb{213, 94, 0}));

  const auto rc = render_recall_chart(dir + "/eval.json", dir + "/recall.png");
  const json rs = read_json(rc.sidecar_path);
  EXPECT_NEAR(rs["recall_percent"]["fused"][0].get<double>(), 90.4, 1e-9);  // fractions become percent
  EXPECT_EQ(rs["recall_percent"]["lidar"].size(), 25u);
  const auto ec = render_error_chart(dir + "/eval.json", dir + "/errors.png");
  const json es = read_json(ec.sidecar_path);
  EXPECT_EQ(es["rank_error_m"]["wifi"][9]["max"], 30.0);
  EXPECT_THROW(render_recall_chart(R"({"modes": {}})", dir + "/x.png"), radiomap::InputError);
}

TEST(CorrelationImage, MatrixFollowsThePaperFormula) {
  const auto dir = temp_dir("corr");
  WifiScan q;
  q.readings = {reading(1, -50), reading(2, -60), reading(3, -70)};
  Fingerprint f = fingerprint(1, 2, {reading(2, -62), reading(1, -54), reading(9, -40)});
  const auto r = render_correlation_matrix(q, f, {}, dir + "/c.png");
  const json s = read_json(r.sidecar_path);
  // rows (query, strongest first): mac1 -50, mac2 -60, mac3 -70; columns: mac9 -40, mac1 -54, mac2 -62.
  EXPECT_NEAR(s["matrix"][0][1].get<double>(), std::log2(50.0 + 54.0), 1e-12);
  EXPECT_NEAR(s["matrix"][1][2].get<double>(), std::log2(60.0 + 62.0), 1e-12);
  EXPECT_EQ(s["matrix"][0][0].get<double>(), 0.0);
  EXPECT_NEAR(s["H"].get<double>(), std::log2(104.0) + std::log2(122.0), 1e-12);
  EXPECT_EQ(s["shared_macs"], 2);
  Fingerprint other = fingerprint(0, 0, {reading(3, -70)});
  EXPECT_EQ(best_correlated_fingerprint(q, {other, f}), 1u);
}

// The check's artifacts: the overlay's title and legend carry the check's verdict and reason; the trajectory by
// verdict colours the queries the check failed, not the ones whose place is wrong; the error view puts each
// query's error on the viridis scale (decoded back through the inverse colour map).
TEST(CheckImages, OverlayStatesTheVerdictAndTrajectoryColoursByVerdictAndError) {
  const auto dir = temp_dir("check_images");
  SiteData site = empty_room_site();
  OverlayOptions o;
  o.margin_m = 0;
  o.verdict = QueryVerdict{false, {"registration error 1.66 m > allowed 0.75 m"}};
  o.query_label = "query 0120";
  const auto r = render_query_overlay(site, kQuery, dir + "/q.png", o);
  const json side = read_json(r.sidecar_path);
  const std::string title = side["verdict"]["title"];
  EXPECT_NE(title.find("query 0120 (FAIL)"), std::string::npos) << title;
  EXPECT_NE(side["verdict"]["line"].get<std::string>().find("1.66 m > allowed 0.75 m"), std::string::npos);
  EXPECT_TRUE(side["verdict"]["failed"].get<bool>());

  json e = json::parse(eval_doc());
  for (int k = 0; k < 10; ++k) {
    // Every place is correct here except 0, 3, 6, 9; errors 0.3 k m on the estimate (k = 0..9).
    e["queries"][k]["fused"]["error_m"] = 0.3 * k;
  }
  e["config"] = {{"correct_radius_m", 3.0}};
  std::ofstream(dir + "/eval.json") << e.dump();
  OverlayOptions t;
  t.colour_by = TrajectoryColour::Verdict;
  for (int k = 0; k < 10; ++k) t.query_verdicts.push_back({k != 4, {}});  // the check failed query 4 only
  const auto tv = render_eval_trajectory(site, dir + "/eval.json", dir + "/verdict.png", t);
  const json vs = read_json(tv.sidecar_path);
  EXPECT_EQ(vs["queries"]["bad"], 1);
  const Image vi = read_png(tv.png_path);
  auto [u, v] = pixel_of(vs, 9.0, 6.0);  // query 4: failed by the check
  EXPECT_EQ(rgb_at(vi, u, v), (Rgb{213, 94, 0}));
  std::tie(u, v) = pixel_of(vs, 7.0, 6.0);  // query 3: wrong place but passed by this check
  EXPECT_EQ(rgb_at(vi, u, v), (Rgb{0, 158, 115}));
  OverlayOptions none;
  none.colour_by = TrajectoryColour::Verdict;  // ... and no verdicts
  EXPECT_THROW(render_eval_trajectory(site, dir + "/eval.json", dir + "/x.png", none), radiomap::UsageError);

  OverlayOptions te;
  te.colour_by = TrajectoryColour::Error;
  const auto tr = render_eval_trajectory(site, dir + "/eval.json", dir + "/error.png", te);
  const json es = read_json(tr.sidecar_path);
  EXPECT_EQ(es["colour_scale"]["max"], 3.0);
  const Image ei = read_png(tr.png_path);
  for (int k : {1, 3, 5, 8}) {
    std::tie(u, v) = pixel_of(es, 1.0 + 2 * k, 6.0);
    const double err = 0.3 * k;
    EXPECT_NEAR(viridis_inverse(rgb_at(ei, u, v), 0.0, 3.0), err, 0.03) << "query " << k;
  }
  EXPECT_EQ(es["queries"]["bad"], 0);  // 2.7 m is the largest error: none beyond the 3 m scale
}

// Labels of crowded candidates: no two label boxes overlap, none leaves the map panel, and every rank is shown.
TEST(OverlayImage, CrowdedCandidateLabelsDoNotOverlap) {
  const auto dir = temp_dir("overlay_labels");
  SiteData site = empty_room_site();
  json q = json::parse(kQuery);
  q["lidar_candidates"] = json::array();
  q["wifi_candidates"] = json::array();
  q["fused"]["error_m"] = 0.5;
  for (int k = 0; k < 10; ++k) {
    // Ten of each within 1.2 m of each other (a few pixels apart at the default scale), around the truth.
    q["lidar_candidates"].push_back(
        {{"keyframe", k}, {"position", {5.0 + 0.13 * k, 3.4 + 0.05 * (k % 3), 0.0}}, {"score", 1.0 - 0.05 * k}});
    q["wifi_candidates"].push_back(
        {{"fingerprint", k}, {"position", {5.1 + 0.12 * k, 2.6 - 0.06 * (k % 4), 0.0}}, {"score", 20.0 - k}});
  }
  OverlayOptions o;
  o.margin_m = 4.0;
  const auto r = render_query_overlay(site, q.dump(), dir + "/q.png", o);
  const json side = read_json(r.sidecar_path);
  const json& placed = side["labels"]["placed"];
  ASSERT_GE(placed.size(), 3u);
  EXPECT_EQ(side["labels"]["hidden"], 0);
  const json& panel = side["pixel_transform"];
  const int px = panel["panel_px"][0], py = panel["panel_px"][1];
  const int pw = panel["panel_size_px"][0], ph = panel["panel_size_px"][1];
  std::set<int> ranks_l, ranks_w;
  for (std::size_t a = 0; a < placed.size(); ++a) {
    const auto& A = placed[a]["box_px"];
    EXPECT_GE(A[0].get<int>(), px);
    EXPECT_GE(A[1].get<int>(), py);
    EXPECT_LE(A[0].get<int>() + A[2].get<int>(), px + pw);
    EXPECT_LE(A[1].get<int>() + A[3].get<int>(), py + ph);
    for (std::size_t b = a + 1; b < placed.size(); ++b) {
      const auto& B = placed[b]["box_px"];
      const bool apart = A[0].get<int>() + A[2].get<int>() <= B[0].get<int>() ||
                         B[0].get<int>() + B[2].get<int>() <= A[0].get<int>() ||
                         A[1].get<int>() + A[3].get<int>() <= B[1].get<int>() ||
                         B[1].get<int>() + B[3].get<int>() <= A[1].get<int>();
      EXPECT_TRUE(apart) << placed[a] << " overlaps " << placed[b];
    }
    const std::string t = placed[a]["text"];
    if (t[0] == 'L' || t[0] == 'W') {
      std::stringstream ss(t.substr(1));
      std::string n;
      while (std::getline(ss, n, ',')) (t[0] == 'L' ? ranks_l : ranks_w).insert(std::stoi(n));
    }
  }
  EXPECT_EQ(ranks_l.size(), 10u);
  EXPECT_EQ(ranks_w.size(), 10u);
  // The error line's label: the fused top-1 is 0.5 m from the truth.
  bool error_label = false;
  for (const auto& p : placed) error_label |= p["text"] == "0.50 m";
  EXPECT_TRUE(error_label) << placed;
}

namespace {

/// The issue's corridor: 200 m x 2.4 m, the survey down its middle, a fingerprint every 0.64 m (313), one AP in
/// the middle; the computing cell is 0.25 m as in the demo.
SiteData long_corridor() {
  SiteData s;
  s.name = "corridor";
  s.free_space = room(200, 2.4, 0.25);
  for (int k = 0; k <= 200; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(k, 1.2, 0);
    s.trajectory.push_back(p);
  }
  for (int k = 0; k < 313; ++k) {
    const double x = 0.32 + 0.64 * k;
    s.fingerprints.push_back(
        fingerprint(x, 1.2, {reading(kAp, static_cast<int>(std::lround(log_distance(std::abs(x - 100.0)))))}));
  }
  return s;
}

/// Of the panel pixels that show a free cell with an interpolated value, the fraction whose colour is the
/// heatmap's (an entry of the viridis table), not a marker's, a line's or a label's.
double heatmap_fraction(const SiteData& site, const json& side, const Image& img) {
  std::set<std::array<std::uint8_t, 3>> lut;
  for (int k = 0; k < 256; ++k) lut.insert(viridis(k / 255.0));
  const auto& t = side["pixel_transform"];
  const int px = t["panel_px"][0], py = t["panel_px"][1], pw = t["panel_size_px"][0], ph = t["panel_size_px"][1];
  const double ppm = t["px_per_m"], x0 = side["extent_m"]["min"][0], y1 = side["extent_m"]["max"][1];
  const auto& g = site.free_space.geometry;
  std::size_t free_px = 0, heat_px = 0;
  for (int v = py; v < py + ph; ++v)
    for (int u = px; u < px + pw; ++u) {
      const double x = x0 + (u - px + 0.5) / ppm, y = y1 - (v - py + 0.5) / ppm;
      const int i = g.col_of(x), j = g.row_of(y);
      // Cells inside the corridor, one cell away from the walls (the wall's anti-aliased edge is not a marker).
      if (!g.contains(i, j) || !site.free_space.is_free(i, j) || !site.free_space.is_free(i, j - 1) ||
          !site.free_space.is_free(i, j + 1))
        continue;
      ++free_px;
      heat_px += lut.count(rgb_at(img, u, v));
    }
  return free_px ? double(heat_px) / double(free_px) : 0.0;
}

}  // namespace

// What a reader sees: at the default settings the heatmap, not the survey's markers, fills the corridor.
TEST(HeatmapImage, CorridorShowsTheHeatmapNotTheMarkersAtTheDefaults) {
  const auto dir = temp_dir("heatmap_corridor");
  const SiteData site = long_corridor();
  const auto r = render_heatmap(site, HeatmapOptions{}, dir + "/default.png");
  const json side = read_json(r.sidecar_path);
  const double f_default = heatmap_fraction(site, side, read_png(r.png_path));
  std::printf("heatmap fraction of the corridor's free-cell pixels at the defaults (%.1f px/m): %.3f\n",
              side["pixel_transform"]["px_per_m"].get<double>(), f_default);
  EXPECT_GE(f_default, 0.8);
  EXPECT_NEAR(side["pixel_transform"]["px_per_m"].get<double>(), MapStyle::kAutoPxPerM, 1e-9);
  // The measure can fail: at the cell's own scale (4 px/m, the old default) the markers cover most of it.
  HeatmapOptions small;
  small.style.px_per_m = 4.0;
  const auto r4 = render_heatmap(site, small, dir + "/small.png");
  const double f_small = heatmap_fraction(site, read_json(r4.sidecar_path), read_png(r4.png_path));
  std::printf("... at 4 px/m: %.3f\n", f_small);
  EXPECT_LT(f_small, f_default - 0.2);
  // Without the trajectory and the fingerprints the corridor is all heatmap.
  HeatmapOptions bare;
  bare.style.draw_trajectory = bare.style.draw_fingerprints = false;
  const auto rb = render_heatmap(site, bare, dir + "/bare.png");
  EXPECT_GE(heatmap_fraction(site, read_json(rb.sidecar_path), read_png(rb.png_path)), 0.999);
  // Output size apart from the computing cell: --width sets the image width.
  HeatmapOptions wide;
  wide.style.width_px = 2000;
  const auto rw = render_heatmap(site, wide, dir + "/wide.png");
  EXPECT_EQ(rw.width, 2000);
  EXPECT_EQ(read_json(rw.sidecar_path)["free_space"]["grid"]["resolution_m"], 0.25);
}

// A crop (the report's details of a long site): the view shows that part of the map only, each pixel as the whole
// map's at the same place and scale (the reference), with its own frame; a legend longer than a flat map's image
// gets room rather than being cut; the sidecar's smallest text is what OpenCV's Hershey font draws at the minimum.
TEST(HeatmapImage, ACropShowsThatPartAsTheWholeMapDoesAndNothingIsCut) {
  const auto dir = temp_dir("heatmap_crop");
  const SiteData site = long_corridor();
  HeatmapOptions whole;
  whole.style.px_per_m = 8.0;
  const auto rw = render_heatmap(site, whole, dir + "/whole.png");
  HeatmapOptions part = whole;
  part.style.crop = true;
  part.style.crop_min = {50.0, -10.0};  // beyond the map in y: cut to the map
  part.style.crop_max = {90.0, 10.0};
  part.style.part_label = "detail 1 of 3";
  const auto rp = render_heatmap(site, part, dir + "/part.png");
  const json sw = read_json(rw.sidecar_path), sp = read_json(rp.sidecar_path);
  EXPECT_DOUBLE_EQ(sp["extent_m"]["min"][0].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(sp["extent_m"]["max"][0].get<double>(), 90.0);
  EXPECT_DOUBLE_EQ(sp["extent_m"]["min"][1].get<double>(), sw["extent_m"]["min"][1].get<double>());
  EXPECT_DOUBLE_EQ(sp["extent_m"]["max"][1].get<double>(), sw["extent_m"]["max"][1].get<double>());
  EXPECT_EQ(sp["pixel_transform"]["panel_size_px"][0].get<int>(), 320);  // 40 m at 8 px/m
  EXPECT_LT(rp.width, rw.width);
  const Image iw = read_png(rw.png_path), ip = read_png(rp.png_path);
  auto pixel = [](const Image& img, const json& side, double x, double y) {
    const auto& t = side["pixel_transform"];
    const double ppm = t["px_per_m"];
    const int u = t["panel_px"][0].get<int>() + int(std::floor((x - side["extent_m"]["min"][0].get<double>()) * ppm));
    const int v = t["panel_px"][1].get<int>() + int(std::floor((side["extent_m"]["max"][1].get<double>() - y) * ppm));
    return std::array<int, 3>{img.at(u, v, 0), img.at(u, v, 1), img.at(u, v, 2)};
  };
  int same = 0, total = 0;
  for (double x = 52.03; x < 88; x += 0.5)
    for (double y : {0.33, 2.03}) {  // off the trajectory (y 1.2) and the fingerprint rings
      ++total;
      same += pixel(iw, sw, x, y) == pixel(ip, sp, x, y);
    }
  EXPECT_GE(same, total * 95 / 100) << same << " of " << total;
  // The flat map at 4 px/m: the legend runs below the 480 px minimum height; the bottom rows stay blank.
  HeatmapOptions flat;
  flat.style.px_per_m = 4.0;
  const auto rf = render_heatmap(site, flat, dir + "/flat.png");
  const Image fi = read_png(rf.png_path);
  int last_ink = 0;
  for (int v = 0; v < fi.height; ++v)
    for (int u = 0; u < fi.width; ++u)
      if (fi.at(u, v, 0) < 200) last_ink = v;
  EXPECT_LT(last_ink, fi.height - 4) << "something drawn at the image's bottom edge: cut";
  // The smallest text: OpenCV's Hershey simplex at the documented minimum scale 0.4 draws capitals that tall.
  cv::Mat m(60, 60, CV_8UC1, cv::Scalar(255));
  cv::putText(m, "H", {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0), 1, cv::LINE_8);
  int top = 60, bottom = -1;
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u)
      if (m.at<std::uint8_t>(v, u) < 128) top = std::min(top, v), bottom = std::max(bottom, v);
  EXPECT_NEAR(sp["image"]["min_text_cap_px"].get<int>(), bottom - top + 1, 1);
  EXPECT_EQ(rp.min_text_cap_px, map_text_cap_px());
  // A crop outside the map is a usage error naming it.
  HeatmapOptions off = whole;
  off.style.crop = true;
  off.style.crop_min = {500.0, 0.0};
  off.style.crop_max = {600.0, 2.0};
  EXPECT_THROW(render_heatmap(site, off, dir + "/off.png"), UsageError);
}

// --scale requirement: each place takes its class's colour (the model's RSSI, away from the class edges).
TEST(HeatmapImage, RequirementScaleClassesFollowTheModel) {
  const auto dir = temp_dir("heatmap_req");
  SiteData site = empty_room_site();
  HeatmapOptions o;
  o.scale = RssiScale::Requirement;
  o.style.draw_trajectory = o.style.draw_fingerprints = false;
  // At the defaults (-67 / -75 dBm: 12 m / 25 m from the AP) nothing in the 20 m x 12 m room is poor.
  const auto r0 = render_heatmap(site, o, dir + "/req0.png");
  EXPECT_EQ(read_json(r0.sidecar_path)["requirement"]["cells_poor"], 0);
  // Configurable thresholds: -55 dBm is 4.0 m, -62 dBm 7.6 m from the AP.
  o.good_dbm = -55;
  o.fair_dbm = -62;
  const auto r = render_heatmap(site, o, dir + "/req.png");
  const json side = read_json(r.sidecar_path);
  EXPECT_EQ(side["colour_scale"]["type"], "requirement");
  const Image img = read_png(r.png_path);
  const Rgb good = {0, 158, 115}, fair = {230, 159, 0}, poor = {213, 94, 0};
  int checked[3] = {0, 0, 0};
  for (double y = 1.0; y < 11.5; y += 0.5)
    for (double x = 1.0; x < 19.5; x += 0.5) {
      const double m = log_distance((Eigen::Vector2d(x, y) - kApPos).norm());
      const auto [u, v] = pixel_of(side, x, y);
      if (m > -55 + 2) {
        EXPECT_EQ(rgb_at(img, u, v), good) << x << "," << y;
        ++checked[0];
      } else if (m < -55 - 2 && m > -62 + 2) {
        EXPECT_EQ(rgb_at(img, u, v), fair) << x << "," << y;
        ++checked[1];
      } else if (m < -62 - 2) {
        EXPECT_EQ(rgb_at(img, u, v), poor) << x << "," << y;
        ++checked[2];
      }
    }
  EXPECT_GT(checked[0], 10);
  EXPECT_GT(checked[1], 10);
  EXPECT_GT(checked[2], 10);
  o.fair_dbm = -40;  // fair above good
  EXPECT_THROW(render_heatmap(site, o, dir + "/bad.png"), radiomap::UsageError);
}

// AP icons on the 2-D maps: every AP drawn, fixed and temporary told apart, labels that do not overlap.
TEST(HeatmapImage, ApIconsWithLabelsThatDoNotOverlap) {
  const auto dir = temp_dir("heatmap_aps");
  SiteData site = empty_room_site();
  for (int k = 0; k < 8; ++k) {
    ApMarker a;
    a.mac = 0x024f1a000010ULL + k;
    a.label = "lab-net " + format_mac(a.mac);
    a.position_map = {8.0 + 0.4 * k, 6.0 + 0.3 * (k % 2), 2.5};  // eight APs within 3 m
    a.temporary = k == 3;
    site.aps.push_back(a);
  }
  const auto r = render_heatmap(site, HeatmapOptions{}, dir + "/aps.png");
  const json side = read_json(r.sidecar_path);
  ASSERT_EQ(side["aps"].size(), 8u);
  std::size_t temporary = 0;
  for (const auto& a : side["aps"]) {
    EXPECT_TRUE(a["label_drawn"].get<bool>()) << a;
    temporary += a["temporary"].get<bool>();
  }
  EXPECT_EQ(temporary, 1u);
  EXPECT_NE(side["aps"][3]["label"].get<std::string>().find("(temp.)"), std::string::npos);
  const json& placed = side["labels"]["placed"];
  ASSERT_EQ(placed.size(), 8u);
  for (std::size_t a = 0; a < placed.size(); ++a)
    for (std::size_t b = a + 1; b < placed.size(); ++b) {
      const auto &A = placed[a]["box_px"], &B = placed[b]["box_px"];
      const bool apart = A[0].get<int>() + A[2].get<int>() <= B[0].get<int>() ||
                         B[0].get<int>() + B[2].get<int>() <= A[0].get<int>() ||
                         A[1].get<int>() + A[3].get<int>() <= B[1].get<int>() ||
                         B[1].get<int>() + B[3].get<int>() <= A[1].get<int>();
      EXPECT_TRUE(apart) << placed[a] << " overlaps " << placed[b];
    }
  // The fixed AP's icon is white at its centre ring, the temporary one's centre is a dot of its fill: both are
  // drawn where the sidecar says.
  const Image img = read_png(r.png_path);
  const auto [u, v] = pixel_of(side, 8.0, 6.0);
  EXPECT_EQ(rgb_at(img, u + 4, v), (Rgb{255, 255, 255}));  // inside the fixed diamond, beside its dark centre
}

// The channel chart counts each AP once, on its channel, per band (the reference: counted here from the readings).
TEST(ChannelChart, CountsEachApOnceOnItsChannelPerBand) {
  const auto dir = temp_dir("channels");
  SiteData site;
  site.name = "chan";
  const std::vector<std::pair<Mac, int>> aps = {{1, 1}, {2, 1}, {3, 6}, {4, 11}, {5, 36}, {6, 36}, {7, 149}, {8, 0}};
  for (int k = 0; k < 5; ++k) {  // every AP heard in every fingerprint: still one AP each
    std::vector<ApReading> rs;
    for (const auto& [mac, ch] : aps) {
      ApReading r = reading(mac, -60 - k);
      r.channel = ch;
      rs.push_back(r);
    }
    site.fingerprints.push_back(fingerprint(k, 0, rs));
  }
  const ViewResult r = render_channel_chart(site, dir + "/channels.png");
  const auto side = nlohmann::json::parse(r.sidecar_json);
  EXPECT_EQ(side.at("aps").get<int>(), 8);
  EXPECT_EQ(side.at("unknown_channel").get<int>(), 1);
  const nlohmann::json expect24 = {{"1", 2}, {"6", 1}, {"11", 1}}, expect5 = {{"36", 2}, {"149", 1}};
  EXPECT_EQ(side.at("aps_per_channel").at("2.4 GHz"), expect24);
  EXPECT_EQ(side.at("aps_per_channel").at("5 GHz"), expect5);
  EXPECT_EQ(r.height, 1200);  // both panels (there are 5 GHz APs)
  site.fingerprints.clear();
  EXPECT_THROW(render_channel_chart(site, dir + "/none.png"), radiomap::UsageError);
}
