// The survey report on plain data and images made here: the PDF is real (pdftoppm renders its pages, pdftotext
// finds the AP table), the HTML is self-contained (every src/href resolves, nothing on the network), the survey
// summary matches analytic values, and the eval section follows Table I of the paper.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/render/offscreen.hpp"
#include "radiomap/render/views.hpp"
#include "radiomap/report/report.hpp"

using namespace radiomap;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) { return test_util::fresh_dir("report", name); }
using test_util::read_bytes;
int sh(const std::string& cmd) { return test_util::shell(cmd); }

/// A w x h test image: a colour gradient with a dark square (any PNG would do; the report only places it).
std::string make_png(const fs::path& dir, const std::string& name, int w, int h) {
  render::Image img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.pixels.resize(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool sq = x > w / 3 && x < 2 * w / 3 && y > h / 3 && y < 2 * h / 3;
      std::uint8_t* p = &img.pixels[(std::size_t(y) * w + x) * 3];
      p[0] = sq ? 20 : std::uint8_t(255 * x / w);
      p[1] = sq ? 20 : std::uint8_t(255 * y / h);
      p[2] = 160;
    }
  const std::string path = (dir / name).string();
  render::write_png(path, img);
  return path;
}

/// A 10 m x 5 m rectangle driven once at 1 m/s, sampled every 0.5 s: 30 m in 30 s.
Trajectory rectangle() {
  Trajectory t;
  const Eigen::Vector2d corners[] = {{0, 0}, {10, 0}, {10, 5}, {0, 5}, {0, 0}};
  double stamp = 100.0;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d a = corners[s], b = corners[s + 1];
    const int n = int(std::lround((b - a).norm() / 0.5));
    for (int i = 0; i < n; ++i) {
      StampedPose p;
      p.stamp = stamp;
      const Eigen::Vector2d q = a + (b - a) * (double(i) / n);
      p.T_map_robot.translation() = Eigen::Vector3d(q.x(), q.y(), 0.4);
      t.push_back(p);
      stamp += 0.5;
    }
  }
  StampedPose last;
  last.stamp = stamp;
  last.T_map_robot.translation() = Eigen::Vector3d(0, 0, 0.4);
  t.push_back(last);
  return t;
}

std::vector<maps::ApInfo> make_aps(int n) {
  std::vector<maps::ApInfo> aps;
  for (int i = 0; i < n; ++i) {
    maps::ApInfo a;
    a.mac = 0x024f1a000000ULL + std::uint64_t(i) * 0x101;
    a.ssid = i % 3 == 0 ? "" : "corridor-net-" + std::to_string(i);
    a.channel = 1 + i % 13;
    a.times_heard = 10 + i;
    a.strongest_rssi_dbm = -40 - i;
    a.position_valid = i % 4 != 3;
    a.position_map = Eigen::Vector3d(1.5 * i, 2.0, 2.5);
    a.position_sigma_m = 1.25;
    aps.push_back(a);
  }
  return aps;
}

/// A hand-written eval.json with the paper's corridor numbers (Table I).
json make_eval() {
  auto mode = [](double r1, double mean, double std, double median) {
    json at = json::array();
    for (int n = 1; n <= 25; ++n) at.push_back(std::min(1.0, r1 + 0.01 * (n - 1)));
    return json{{"recall_at", at},
                {"top1_recall", r1},
                {"mean_error_m", mean},
                {"std_error_m", std},
                {"median_error_m", median}};
  };
  json queries = json::array();
  for (int i = 0; i < 5; ++i)
    queries.push_back({{"index", i},
                       {"scan_file", "run1/lidar/" + std::to_string(1000 + i) + ".pcd"},
                       {"fused",
                        {{"error_m", i == 3 ? 42.5 : 0.8},
                         {"correct", i != 3},
                         {"branch", "intersection"},
                         {"reason", i == 3 ? "aliased corridor" : ""}}},
                       {"time_ms", 12.0}});
  return {{"store", "corridors.store"},
          {"queries_dir", "survey/run1"},
          {"config", {{"correct_radius_m", 3.0}, {"noise_fraction", 0.4}, {"lidar_noise_var", 0.015}}},
          {"modes",
           {{"lidar", mode(0.887, 6.8, 16.2, 1.1)},
            {"wifi", mode(0.798, 4.2, 13.1, 2.2)},
            {"fused", mode(0.969, 3.3, 9.5, 0.9)}}},
          {"registration",
           {{"translation_error_m", {{"mean", 0.12}, {"median", 0.08}, {"max", 0.9}}},
            {"yaw_error_deg", {{"mean", 0.4}, {"median", 0.3}, {"max", 2.0}}},
            {"converged_fraction", 0.98}}},
          {"timing_ms", {{"median", 12.0}, {"max", 12.0}}},
          {"queries", queries}};
}

struct Fixture {
  fs::path dir;
  report::SurveySummary survey;
  std::vector<maps::ApInfo> aps;
  report::ReportFigures figs;
  eval::EvalDocument eval = eval::read_eval_json(make_eval(), "eval.json");  // the one eval.json reader
};

Fixture make_fixture(const std::string& name, int n_aps) {
  Fixture f;
  f.dir = temp_dir(name);
  const fs::path img = f.dir / "src_images";
  fs::create_directories(img);
  std::vector<maps::Keyframe> kfs(7);
  kfs[5].session = 1;
  std::vector<Fingerprint> fps(20);
  f.survey = report::summarize_survey(rectangle(), kfs, fps, std::size_t(n_aps));
  f.survey.store_dir = "corridors.store";
  f.survey.store_version = 2;
  f.survey.schema_version = 1;
  f.aps = make_aps(n_aps);
  f.figs.heatmaps.push_back({make_png(img, "heat.png", 640, 400), "Strongest RSSI"});
  f.figs.coverage.push_back({make_png(img, "gaps.png", 640, 400), "Coverage gaps"});
  f.figs.gaps = {{12.5, {3, 4}, {1, 2}, {5, 6}, "far from fingerprints"},
                 {2.25, {8, 1}, {7.5, 0.5}, {9, 2}, "weak signal"}};
  f.figs.gaps_listed = true;
  f.figs.views_3d.push_back({make_png(img, "view.png", 1280, 720), "Oblique 3D view"});
  f.figs.relocalization.push_back({make_png(img, "recall.png", 800, 500), "Recall@N"});
  f.figs.relocalization.push_back({make_png(img, "traj.png", 800, 800), "Trajectory correctness"});
  return f;
}

std::string script(const std::string& name) { return std::string(RADIOMAP_SOURCE_DIR) + "/tests/report/" + name; }

}  // namespace

TEST(ReportSummary, RectangleSurveyMatchesAnalyticValues) {
  std::vector<maps::Keyframe> kfs(3);
  kfs[2].session = 1;
  std::vector<Fingerprint> fps(2);
  fps[1].position_map = Eigen::Vector3d(12.0, -1.0, 1.0);  // outside the trajectory: grows the extent
  fps[1].session = 2;
  const auto s = report::summarize_survey(rectangle(), kfs, fps, 4);
  EXPECT_NEAR(s.length_m, 30.0, 1e-9);
  EXPECT_NEAR(s.duration_s, 30.0, 1e-9);
  EXPECT_EQ(s.trajectory_poses, 61u);
  EXPECT_EQ(s.lidar_frames, 3u);
  EXPECT_EQ(s.wifi_scans, 2u);
  EXPECT_EQ(s.runs, 3u);  // sessions 0, 1, 2
  EXPECT_EQ(s.aps, 4u);
  EXPECT_TRUE(s.extent_min.isApprox(Eigen::Vector3d(0, -1, 0.0)));
  EXPECT_TRUE(s.extent_max.isApprox(Eigen::Vector3d(12, 5, 1.0)));
  const auto empty = report::summarize_survey({}, {}, {}, 0);
  EXPECT_EQ(empty.length_m, 0.0);
  EXPECT_EQ(empty.runs, 0u);
}

TEST(ReportFiles, PdfIsRealAndCarriesTheApTable) {
  const Fixture f = make_fixture("pdf", 12);
  const auto doc = report::build_report_document(f.survey, f.aps, &f.eval, f.figs, report::ReportConfig{});
  const fs::path out = f.dir / "out";
  fs::create_directories(out);
  const auto r = report::write_report_files(doc, out.string());
  ASSERT_GE(r.pdf_pages, 2);
  // pdftoppm turns every page into an image.
  ASSERT_EQ(sh("pdftoppm -r 30 -png " + r.pdf_path + " " + (f.dir / "page").string()), 0);
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(f.dir))
    if (e.path().filename().string().rfind("page", 0) == 0 && e.path().extension() == ".png") ++pngs;
  EXPECT_EQ(pngs, r.pdf_pages);
  // pdfinfo agrees on the page count.
  ASSERT_EQ(sh("pdfinfo " + r.pdf_path + " > " + (f.dir / "info.txt").string()), 0);
  const std::string info = read_bytes(f.dir / "info.txt");
  const auto at = info.find("Pages:");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(std::stoi(info.substr(at + 6)), r.pdf_pages);
  // pdftotext finds every MAC of the AP table, the SSIDs, and Table I's rows.
  ASSERT_EQ(sh("pdftotext -layout " + r.pdf_path + " " + (f.dir / "text.txt").string()), 0);
  const std::string text = read_bytes(f.dir / "text.txt");
  for (const auto& a : f.aps) EXPECT_NE(text.find(format_mac(a.mac)), std::string::npos) << format_mac(a.mac);
  EXPECT_NE(text.find("corridor-net-1"), std::string::npos);
  EXPECT_NE(text.find("(hidden)"), std::string::npos);
  EXPECT_NE(text.find("Table I"), std::string::npos);
  EXPECT_NE(text.find("LiDAR + Wi-Fi"), std::string::npos);
  EXPECT_NE(text.find("96.9 %"), std::string::npos);
  EXPECT_NE(text.find("30.0 m"), std::string::npos);          // survey length
  EXPECT_NE(text.find("12.5"), std::string::npos);            // a gap's area
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

TEST(ReportFiles, LongApTablePaginatesWithEveryRow) {
  const Fixture f = make_fixture("long", 150);
  const auto doc = report::build_report_document(f.survey, f.aps, nullptr, f.figs, report::ReportConfig{});
  const fs::path out = f.dir / "out";
  fs::create_directories(out);
  const auto r = report::write_report_files(doc, out.string());
  ASSERT_EQ(sh("pdftotext " + r.pdf_path + " " + (f.dir / "text.txt").string()), 0);
  const std::string text = read_bytes(f.dir / "text.txt");
  for (const auto& a : f.aps) EXPECT_NE(text.find(format_mac(a.mac)), std::string::npos) << format_mac(a.mac);
  EXPECT_EQ(text.find("Table I"), std::string::npos);         // no eval, no relocalization section
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

TEST(ReportFiles, HtmlIsSelfContained) {
  const Fixture f = make_fixture("html", 6);
  const auto doc = report::build_report_document(f.survey, f.aps, &f.eval, f.figs, report::ReportConfig{});
  const fs::path out = f.dir / "out";
  fs::create_directories(out);
  const auto r = report::write_report_files(doc, out.string());
  EXPECT_EQ(r.figures, 5u);
  std::string macs;
  for (const auto& a : f.aps) macs += " " + format_mac(a.mac);
  EXPECT_EQ(sh(std::string(RADIOMAP_PYTHON3) + " " + script("check_html.py") + " " + r.html_path + macs +
               " 'Table I' 'LiDAR + Wi-Fi'"),
            0);
  // The source folder of the images can go away: the report keeps its own copies.
  fs::remove_all(f.dir / "src_images");
  EXPECT_EQ(sh(std::string(RADIOMAP_PYTHON3) + " " + script("check_html.py") + " " + r.html_path), 0);
  // The checker fails on a missing image and on a network reference (so the test above can fail).
  fs::remove(out / "images" / "fig01.png");
  EXPECT_NE(sh(std::string(RADIOMAP_PYTHON3) + " " + script("check_html.py") + " " + r.html_path + " 2>/dev/null"), 0);
  std::ofstream(out / "net.html") << "<html><body><img src=\"https://example.org/x.png\"></body></html>";
  EXPECT_NE(sh(std::string(RADIOMAP_PYTHON3) + " " + script("check_html.py") + " " + (out / "net.html").string() +
               " 2>/dev/null"),
            0);
  // report.json carries Table I for machines.
  const json rj = json::parse(read_bytes(out / "report.json"));
  bool found = false;
  for (const auto& s : rj["sections"])
    for (const auto& b : s["blocks"])
      if (b.contains("table") && b["table"]["caption"].get<std::string>().rfind("Table I.", 0) == 0) {
        found = true;
        EXPECT_EQ(b["table"]["rows"][2], json::array({"LiDAR + Wi-Fi", "96.9 %", "3.30", "9.50", "0.90"}));
      }
  EXPECT_TRUE(found);
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

TEST(ReportFiles, SameInputsGiveIdenticalFiles) {
  const Fixture f = make_fixture("det", 5);
  const auto doc = report::build_report_document(f.survey, f.aps, &f.eval, f.figs, report::ReportConfig{});
  for (const char* d : {"a", "b"}) {
    fs::create_directories(f.dir / d);
    report::write_report_files(doc, (f.dir / d).string());
  }
  for (const char* file : {"index.html", "report.pdf", "report.json", "images/fig01.png"})
    EXPECT_TRUE(read_bytes(f.dir / "a" / file) == read_bytes(f.dir / "b" / file)) << file << " differs";
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

TEST(ReportFiles, MissingFigureIsAnInputErrorAndWritesNothing) {
  Fixture f = make_fixture("missing", 3);
  f.figs.views_3d.push_back({(f.dir / "nope.png").string(), "gone"});
  const auto doc = report::build_report_document(f.survey, f.aps, nullptr, f.figs, report::ReportConfig{});
  const fs::path out = f.dir / "out";
  fs::create_directories(out);
  try {
    report::write_pdf(doc, (out / "report.pdf").string());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.png"), std::string::npos);
  }
  EXPECT_TRUE(fs::is_empty(out));
  std::ofstream(f.dir / "bad.png") << "not a png";
  f.figs.views_3d.back().image_path = (f.dir / "bad.png").string();
  const auto doc2 = report::build_report_document(f.survey, f.aps, nullptr, f.figs, report::ReportConfig{});
  EXPECT_THROW(report::write_pdf(doc2, (out / "report.pdf").string()), InputError);
  EXPECT_TRUE(fs::is_empty(out));
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

TEST(ReportDocument, EvalSectionFollowsTableOneAndNamesMissingFields) {
  const Fixture f = make_fixture("eval", 2);
  const auto doc = report::build_report_document(f.survey, f.aps, &f.eval, f.figs, report::ReportConfig{});
  ASSERT_EQ(doc.sections.back().id, "relocalization");
  const auto& blocks = doc.sections.back().blocks;
  const report::Table* t1 = nullptr;
  const report::Table* wrong = nullptr;
  for (const auto& b : blocks)
    if (b.kind == report::Block::Kind::kTable) (t1 ? wrong : t1) = t1 ? wrong : &b.table;
  for (const auto& b : blocks)
    if (b.kind == report::Block::Kind::kTable && b.table.caption.rfind("Queries whose", 0) == 0) wrong = &b.table;
  ASSERT_TRUE(t1 && wrong);
  ASSERT_EQ(t1->rows.size(), 3u);
  EXPECT_EQ(t1->rows[0], (std::vector<std::string>{"LiDAR-based", "88.7 %", "6.80", "16.20", "1.10"}));
  EXPECT_EQ(t1->rows[1], (std::vector<std::string>{"Wi-Fi-based", "79.8 %", "4.20", "13.10", "2.20"}));
  ASSERT_EQ(wrong->rows.size(), 1u);  // only query 3 is wrong
  EXPECT_EQ(wrong->rows[0][0], "3");
  EXPECT_EQ(wrong->rows[0][2], "42.50");
  EXPECT_NE(wrong->caption.find("1 of 5"), std::string::npos);
  // Queries off the map (eval.hpp) are named with the top-1 over every query, and only when there are some.
  auto off_map_line = [&](const report::Document& d) {
    for (const auto& b : d.sections.back().blocks)
      for (const auto& kv : b.items)
        if (kv.first == "Queries off the map") return kv.second;
    return std::string();
  };
  EXPECT_EQ(off_map_line(doc), "");
  json off = make_eval();
  off["off_map_queries"] = 1;
  off["modes"]["fused"]["top1_recall_all"] = 0.8;
  const eval::EvalDocument off_doc = eval::read_eval_json(off, "eval.json");
  EXPECT_EQ(off_map_line(report::build_report_document(f.survey, f.aps, &off_doc, f.figs, report::ReportConfig{})),
            "1 of 5 (no map place within the correct radius of the truth: left out of recall, in the errors); fused "
            "top-1 over every query 80.0 %");

  json bad = make_eval();
  bad["modes"]["fused"].erase("mean_error_m");
  try {
    const eval::EvalDocument bad_doc = eval::read_eval_json(bad, "run/eval.json");
    report::build_report_document(f.survey, f.aps, &bad_doc, f.figs, report::ReportConfig{}, "run/eval.json");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run/eval.json: field 'modes.fused.mean_error_m': missing"), std::string::npos)
        << e.what();
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);  // kept for inspection on failure
}

namespace {
/// The summary's key-values of a built report (section "summary").
std::map<std::string, std::string> summary_values(const report::Document& doc) {
  std::map<std::string, std::string> out;
  for (const auto& sec : doc.sections)
    if (sec.id == "summary")
      for (const auto& b : sec.blocks)
        for (const auto& kv : b.items) out[kv.first] = kv.second;
  return out;
}
}  // namespace

// The summary prints what a survey engineer reads: no "-0.0", a flat extent as one level, the scanner and the
// bands, the survey date from the data and the report date from an option or SOURCE_DATE_EPOCH (never the clock).
TEST(ReportSummary, DatesScannerBandsAndNoNegativeZero) {
  Fixture f = make_fixture("summary_text", 3);
  f.survey.extent_min = {-0.04, 0.0, 0.6};
  f.survey.extent_max = {10.0, 5.0, 0.6};
  f.survey.lidar_model = "vlp16-hires";
  f.aps[0].channel = 1;
  f.aps[1].channel = 6;
  f.aps[2].channel = 36;
  report::ReportConfig cfg;
  cfg.report_date = report::report_date("2026-12-16");
  const auto kv = summary_values(report::build_report_document(f.survey, f.aps, nullptr, f.figs, cfg));
  const std::string extent = kv.at("Map extent (map frame)");
  EXPECT_EQ(extent.find("-0.0"), std::string::npos) << extent;
  EXPECT_NE(extent.find("x 0.0 .. 10.0 m"), std::string::npos) << extent;
  EXPECT_NE(extent.find("z 0.6 m"), std::string::npos) << extent;
  EXPECT_EQ(extent.find("0.6 .. 0.6"), std::string::npos) << extent;
  EXPECT_EQ(kv.at("LiDAR scanner"), "vlp16-hires");
  EXPECT_EQ(kv.at("Wi-Fi bands"), "2.4 GHz (channels 1, 6; 2 APs); 5 GHz (channels 36; 1 APs)");
  EXPECT_EQ(kv.at("Report date"), "2026-12-16");
  // Survey date: Unix stamps give the UTC date; the simulator's relative stamps say so.
  EXPECT_EQ(report::survey_date_text(1781600000.0, 1781603600.0), "2026-06-16 08:53 .. 09:53 UTC");
  EXPECT_NE(report::survey_date_text(100.0, 120.7).find("relative stamps t = 100.0 .. 120.7 s"), std::string::npos);
  // The report date: the option wins, else SOURCE_DATE_EPOCH; malformed input is a usage error.
  ::setenv("SOURCE_DATE_EPOCH", "1781600000", 1);
  EXPECT_EQ(report::report_date(""), "2026-06-16 (SOURCE_DATE_EPOCH)");
  EXPECT_EQ(report::report_date("2025-01-31"), "2025-01-31");
  ::setenv("SOURCE_DATE_EPOCH", "soon", 1);
  EXPECT_THROW(report::report_date(""), radiomap::UsageError);
  ::unsetenv("SOURCE_DATE_EPOCH");
  EXPECT_EQ(report::report_date(""), "");
  EXPECT_THROW(report::report_date("16.12.2026"), radiomap::UsageError);
}

// The requirements section prints the check's verdict, the share per criterion and one row per failing area (the
// largest first, cut at max_requirement_rows with a note), from a RequirementsResult given here.
TEST(ReportDocument, RequirementsSectionGivesTheVerdictAndEveryFailingArea) {
  const Fixture f = make_fixture("requirements", 1);
  report::ReportFigures figs = f.figs;
  radio::RequirementsResult q;
  q.profile.name = "voice";
  q.profile.min_rssi_dbm = -67;
  q.profile.min_area_share = 0.95;
  q.measured_m2 = 200.0;
  q.not_measured_m2 = 12.5;
  q.passing_m2 = 150.0;
  q.rssi_ok_m2 = 150.0;
  q.passed = false;
  for (int i = 0; i < 5; ++i) {
    radio::RequirementArea a;
    a.area_m2 = 20.0 - 2.0 * i;
    a.weak_m2 = a.area_m2;
    a.centroid = Eigen::Vector2d(10.0 * i, 1.0);
    q.failing.push_back(a);
  }
  figs.requirements = q;
  report::ReportConfig cfg;
  cfg.max_requirement_rows = 3;
  const auto doc = report::build_report_document(f.survey, f.aps, nullptr, figs, cfg);
  const report::Section* sec = nullptr;
  for (const auto& s : doc.sections)
    if (s.id == "requirements") sec = &s;
  ASSERT_NE(sec, nullptr);
  EXPECT_EQ(sec->title, "Requirements: voice (FAIL)");
  ASSERT_GE(sec->blocks.size(), 3u);
  EXPECT_NE(sec->blocks[0].text.find("FAIL: 75.0 % of the measured free space (200.0 m2)"), std::string::npos)
      << sec->blocks[0].text;
  EXPECT_NE(sec->blocks[0].text.find("required 95.0 %"), std::string::npos);
  const report::Table& share = sec->blocks[1].table;
  ASSERT_EQ(share.rows.size(), 2u);  // the one criterion required, and all criteria
  EXPECT_EQ(share.rows[0], (std::vector<std::string>{"strongest AP", "150.0", "75.0"}));
  const report::Table& areas = sec->blocks[2].table;
  ASSERT_EQ(areas.rows.size(), 3u);
  EXPECT_EQ(areas.rows[0][1], "20.0");
  EXPECT_EQ(areas.rows[2][1], "16.0");
  EXPECT_EQ(areas.rows[1][5], "10.0, 1.0");
  EXPECT_NE(areas.caption.find("5 failing areas"), std::string::npos) << areas.caption;
  EXPECT_NE(areas.caption.find("the 3 largest listed"), std::string::npos) << areas.caption;
  // Without a profile there is no such section.
  for (const auto& s : report::build_report_document(f.survey, f.aps, nullptr, f.figs, cfg).sections)
    EXPECT_NE(s.id, "requirements");
  if (!::testing::Test::HasFailure()) fs::remove_all(f.dir);
}

// ---- Figures on the PDF's pages (issue 14): raster text inside a figure stays >= 7 pt.

namespace {

using test_util::pdf_images;
using test_util::pdf_landscape_pages;
using test_util::seven_pt_within_rounding;
using test_util::text_pt;

}  // namespace

TEST(PdfLayout, AFigureGoesLandscapeWhenPortraitWouldShrinkItsTextBelowSevenPoints) {
  const fs::path dir = temp_dir("pdf_layout");
  report::Document doc;
  doc.title = "layout";
  report::Section a{"a", "Fits portrait", {}};
  a.blocks.push_back(report::Block::figure_of(make_png(dir, "small.png", 600, 300), "small", 9));
  report::Section b{"b", "Wide", {}};
  b.blocks.push_back(report::Block::figure_of(make_png(dir, "wide.png", 1100, 500), "wide", 9));
  b.blocks.push_back(report::Block::figure_of(make_png(dir, "long.png", 3000, 400), "too long for any page", 9));
  report::Section c{"c", "No text", {}};
  c.blocks.push_back(report::Block::paragraph("text goes back to a portrait page"));
  c.blocks.push_back(report::Block::figure_of(make_png(dir, "plain.png", 1100, 500), "no text inside", 0));
  doc.sections = {a, b, c};
  const auto r = report::write_pdf(doc, (dir / "layout.pdf").string());

  // A4 = 595.28 x 841.89 pt, 48 pt margins: 499.28 pt across a portrait page, 745.89 across a landscape one.
  const auto images = pdf_images(dir / "layout.pdf", dir);
  const auto land = pdf_landscape_pages(dir / "layout.pdf", dir);
  ASSERT_EQ(images.size(), 4u);
  ASSERT_EQ(int(land.size()) - 1, r.pages);
  // 1: 600 px at 1 pt/px is wider than 499 pt: shrunk to the width, 9 px capitals at 0.83 pt/px = 10.3 pt.
  EXPECT_FALSE(land.at(images[0].page));
  EXPECT_NEAR(images[0].ppi, 72.0 * 600 / 499.28, 0.6);
  EXPECT_GE(text_pt(9, images[0].ppi), 10.0);
  // 2: portrait would give 499.28 / 1100 = 0.454 pt/px (5.6 pt): on a landscape page at 745.89 / 1100 (8.4 pt).
  EXPECT_TRUE(land.at(images[1].page));
  EXPECT_NEAR(images[1].ppi, 72.0 * 1100 / 745.89, 0.6);
  EXPECT_GE(text_pt(9, images[1].ppi), seven_pt_within_rounding(images[1].ppi));
  // 3: too long even across a landscape page (2.2 pt): as wide as that page, and counted.
  EXPECT_TRUE(land.at(images[2].page));
  EXPECT_NEAR(images[2].ppi, 72.0 * 3000 / 745.89, 0.6);
  EXPECT_LT(text_pt(9, images[2].ppi), 7.0);
  EXPECT_EQ(r.figures_below_min_text, 1u);
  // 4: no text inside: portrait (after section c's paragraph, on a portrait page), shrunk to the width.
  EXPECT_FALSE(land.at(images[3].page));
  EXPECT_NEAR(images[3].ppi, 72.0 * 1100 / 499.28, 0.6);
  // The writer's own account agrees with poppler's reading.
  ASSERT_EQ(r.figures.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.figures[k].page, images[k].page) << k;
    EXPECT_EQ(r.figures[k].landscape, bool(land.at(images[k].page))) << k;
    EXPECT_NEAR(72.0 / r.figures[k].scale_pt_per_px, images[k].ppi, 0.6) << k;
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

namespace {

/// The image [px] of a map part of w_m x h_m metres at ppm, with the renderer's frame.
Eigen::Vector2d image_px(double w_m, double h_m, double ppm, const report::MapPageConfig& c) {
  return {c.frame_left_px + c.frame_right_px + w_m * ppm,
          std::max<double>(render::MapFrame::kMinHeight, c.frame_top_px + c.frame_bottom_px + c.header_px + h_m * ppm)};
}

}  // namespace

TEST(MapPagePlan, EverySiteSizeFitsItsPageWithSevenPointTextAndLongSitesGetDetails) {
  const report::PdfConfig pdf;
  const report::MapPageConfig c = report::renderer_map_page_config();
  ASSERT_GT(c.text_cap_px, 0);
  const double scale = 7.0 * 0.729 / c.text_cap_px;  // [pt/px] 7 pt text
  const double port_w = 595.28 - 96, land_w = 841.89 - 96, land_h = 595.28 - 96 - 12;
  struct Site {
    double w, h;
    bool landscape, details;
  };
  // A room, a 180 m corridor (the corridors example), a 510 x 200 m mine, a 2 km tunnel, a 600 m square.
  for (const Site s : {Site{40, 30, false, false}, Site{180, 30, true, false}, Site{510, 200, true, true},
                       Site{2000, 12, true, true}, Site{600, 600, true, true}}) {
    SCOPED_TRACE(std::to_string(s.w) + " x " + std::to_string(s.h) + " m");
    const auto p = report::plan_map_pages({-3, 5}, {-3 + s.w, 5 + s.h}, pdf, c);
    EXPECT_EQ(p.landscape, s.landscape);
    EXPECT_LE(p.px_per_m, 16.0);
    // The whole map at 7 pt text fits across its page.
    const Eigen::Vector2d whole = image_px(s.w, s.h, p.px_per_m, c);
    EXPECT_LE(whole.x() * scale, p.landscape ? land_w : port_w);
    EXPECT_LE(whole.y() * scale, p.landscape ? land_h : 0.62 * (841.89 - 96 - 12));
    if (!p.landscape) {
      EXPECT_GE(p.px_per_m, c.portrait_px_per_m);
    }
    ASSERT_EQ(!p.details.empty(), s.details);
    if (p.details.empty()) {
      EXPECT_GE(p.px_per_m, c.min_px_per_m);
      continue;
    }
    EXPECT_LT(p.px_per_m, c.min_px_per_m);
    EXPECT_NEAR(p.detail_px_per_m, c.tile_px_per_m, 1.5);  // the details' scale, fitted to whole parts
    EXPECT_GE(p.detail_px_per_m, c.tile_px_per_m - 1e-9);
    // Every detail fits a landscape page at 7 pt; together they cover the extent, neighbours overlapping.
    for (const auto& d : p.details) {
      const Eigen::Vector2d img = image_px(d.max.x() - d.min.x(), d.max.y() - d.min.y(), p.detail_px_per_m, c);
      EXPECT_LE(img.x() * scale, land_w);
      EXPECT_LE(img.y() * scale, land_h);
    }
    for (double x = -3; x <= -3 + s.w; x += s.w / 97)
      for (double y = 5; y <= 5 + s.h; y += s.h / 89) {
        bool in = false;
        for (const auto& d : p.details)
          in = in || (x >= d.min.x() - 1e-9 && x <= d.max.x() + 1e-9 && y >= d.min.y() - 1e-9 && y <= d.max.y() + 1e-9);
        ASSERT_TRUE(in) << x << ", " << y;
      }
    for (std::size_t k = 1; k < p.details.size(); ++k) {  // neighbours in a row share a strip of the map
      const auto &l = p.details[k - 1], &r = p.details[k];
      if (l.max.y() != r.max.y()) continue;
      EXPECT_GT(l.max.x() - r.min.x(), 0.0);
      EXPECT_LE(l.max.x() - r.min.x(), c.overlap_m + 1e-9);
    }
  }
  EXPECT_THROW(report::plan_map_pages({0, 0}, {0, 10}, pdf, c), UsageError);
}
