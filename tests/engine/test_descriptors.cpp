// Descriptor extractors against references: the known yaw of ray-cast scans, exact geometry of the projection.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b, 2 * kPi);
  if (d > kPi) d -= 2 * kPi;
  if (d < -kPi) d += 2 * kPi;
  return std::abs(d) * 180.0 / kPi;
}

TEST(RangeImage, ProjectsKnownPointsToTheirPixels) {
  LidarModel m = LidarModel::vlp16_hires();
  m.azimuth_bins = 360;
  LidarScan scan;
  // +x at the highest ring: column 180 (azimuth 0 is half-way from +180 going clockwise), row 0.
  const double el = 10.0 * kPi / 180.0;
  scan.points.emplace_back(static_cast<float>(5 * std::cos(el)), 0.0f, static_cast<float>(5 * std::sin(el)));
  // azimuth +90.5 deg on the lowest ring: column 89 (spans (90, 91] deg), row 15.
  const double az = 90.5 * kPi / 180.0;
  scan.points.emplace_back(static_cast<float>(7 * std::cos(el) * std::cos(az)),
                           static_cast<float>(7 * std::cos(el) * std::sin(az)), static_cast<float>(-7 * std::sin(el)));
  scan.points.emplace_back(0.0f, 0.0f, 0.0f);  // below min range: dropped
  const RangeImage img = reloc::project_to_range_image(scan, m);
  ASSERT_EQ(img.rows, 16);
  ASSERT_EQ(img.cols, 360);
  EXPECT_NEAR(img.at(0, 180), 5.0f, 1e-4);
  EXPECT_NEAR(img.at(15, 89), 7.0f, 1e-4);
  int valid = 0;
  for (float v : img.range) valid += v >= 0.0f;
  EXPECT_EQ(valid, 2);
  EXPECT_TRUE(img.empty_at(3, 3));
}

TEST(RangeImage, KeepsTheNearestReturnInAPixel) {
  LidarModel m = LidarModel::planar(180, 180, 80);
  LidarScan scan;
  scan.points.emplace_back(9.0f, 0.01f, 0.0f);
  scan.points.emplace_back(4.0f, 0.01f, 0.0f);
  const RangeImage img = reloc::project_to_range_image(scan, m);
  ASSERT_EQ(img.rows, 1);
  float nearest = -1;
  for (float v : img.range)
    if (v >= 0) nearest = v;
  EXPECT_NEAR(nearest, 4.0f, 1e-3);
}

class YawFromW : public ::testing::TestWithParam<std::string> {};

// The yaw from two w vectors within 2 deg on scans rotated by known angles (issue 5), 16 and 32 rings, planar.
TEST_P(YawFromW, RecoversKnownRotations) {
  const test::Scene scene;
  for (const LidarModel& model : {LidarModel::vlp16_hires(), LidarModel::os1_32(), LidarModel::planar(360, 360, 80)}) {
    const auto ex = make_extractor(GetParam(), model);
    const LidarScan ref_scan = test::cast_scan(scene, model, 1.0, 0.5, 0.0);
    const Descriptor ref = ex->extract(ref_scan);
    for (double yaw_deg : {-170.0, -93.3, -45.0, -12.7, 3.1, 30.0, 77.7, 135.0, 179.0}) {
      const double yaw = yaw_deg * kPi / 180.0;
      const LidarScan q_scan = test::cast_scan(scene, model, 1.0, 0.5, yaw, 0.37 * kPi / 180.0);
      const Descriptor q = ex->extract(q_scan);
      const double est = ex->yaw_between(ref, q);
      // Scan Context: the best column shift of 6-deg sectors, refined by a parabola, so it gets 4 deg.
      EXPECT_LT(angle_diff_deg(est, yaw), GetParam() == "scancontext" ? 4.0 : 2.0)
          << GetParam() << " " << model.name << " yaw " << yaw_deg << " estimated " << est * 180 / kPi;
      // q is orientation-invariant: the rotated scan's q is much closer to its own place than to another place.
      if (GetParam() == "fourier") {
        const Descriptor other = ex->extract(test::cast_scan(scene, model, -7.0, 6.0, yaw));
        EXPECT_LT((q.q - ref.q).norm(), 0.5 * (other.q - ref.q).norm()) << model.name << " yaw " << yaw_deg;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Extractors, YawFromW, ::testing::Values("fourier", "scancontext", "histogram"));

TEST(Fourier, WorksForTheIntelPlanarScanner) {
  const LidarModel model = LidarModel::planar(180, 180, 80);
  const auto ex = make_extractor("fourier", model);
  const test::Scene scene;
  const Descriptor a = ex->extract(test::cast_scan(scene, model, 0.0, 0.0, 0.2));
  EXPECT_NEAR(a.q.norm(), 1.0, 1e-5);
  EXPECT_NEAR(a.w.norm(), 1.0, 1e-5);
  // a small rotation keeps most of the half-plane in view: yaw still recovered
  const Descriptor b = ex->extract(test::cast_scan(scene, model, 0.0, 0.0, 0.2 + 15 * kPi / 180));
  EXPECT_LT(angle_diff_deg(ex->yaw_between(a, b), 15 * kPi / 180), 2.0);
}

// The paper's distance written out independently: for every shift n, 1 - the mean cosine similarity of the
// columns occupied in both (query column j against reference column j + n); D = the minimum over n.
double paper_distance(const std::vector<float>& ref, const std::vector<float>& qry, int R, int S, int* best_shift) {
  double best = 2.0;
  for (int n = 0; n < S; ++n) {
    double sum = 0.0;
    int valid = 0;
    for (int j = 0; j < S; ++j) {
      double dot = 0.0, a2 = 0.0, b2 = 0.0;
      for (int i = 0; i < R; ++i) {
        const double a = ref[static_cast<std::size_t>(i * S + (j + n) % S)],
                     b = qry[static_cast<std::size_t>(i * S + j)];
        dot += a * b;
        a2 += a * a;
        b2 += b * b;
      }
      if (a2 == 0.0 || b2 == 0.0) continue;
      sum += dot / std::sqrt(a2 * b2);
      ++valid;
    }
    const double d = valid ? 1.0 - sum / valid : 1.0;
    if (d < best) {
      best = d;
      *best_shift = n;
    }
  }
  return best;
}

TEST(ScanContext, ColumnShiftDistanceMatchesThePapersFormula) {
  const LidarModel model = LidarModel::vlp16_hires();
  const auto ex = make_extractor("scancontext", model);
  ASSERT_EQ(ex->rerank_candidates(), 10u);
  const int R = 20, S = 60;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  for (int trial = 0; trial < 20; ++trial) {
    Descriptor a, b;
    a.code.resize(R * S);
    b.code.resize(R * S);
    for (auto& v : a.code) v = u(rng) < 1.0f ? 0.0f : u(rng);
    for (auto& v : b.code) v = u(rng) < 1.0f ? 0.0f : u(rng);
    for (int i = 0; i < R; ++i) a.code[static_cast<std::size_t>(i * S + trial % S)] = 0.0f;  // an empty column
    int shift = -1;
    const double want = paper_distance(a.code, b.code, R, S, &shift);
    const DescriptorComparison got = ex->compare(a, b);
    EXPECT_NEAR(got.distance, want, 1e-9) << trial;
    // The reference turned by k sectors (query column j = reference column j + k): distance 0, yaw k sectors.
    const int k = (7 * trial + 3) % S;
    Descriptor turned;
    turned.code.resize(R * S);
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < S; ++j)
        turned.code[static_cast<std::size_t>(i * S + j)] = a.code[static_cast<std::size_t>(i * S + (j + k) % S)];
    const DescriptorComparison same = ex->compare(a, turned);
    EXPECT_NEAR(same.distance, 0.0, 1e-9);
    EXPECT_LT(angle_diff_deg(same.yaw_rad, k * 2 * kPi / S), 3.0) << "k " << k;
  }
  Descriptor no_code;
  EXPECT_THROW(ex->compare(no_code, no_code), UsageError);
}

TEST(ScanContext, RingKeyIsTheOccupiedFractionOfEachRing) {
  const LidarModel model = LidarModel::planar(360, 360, 80);
  const auto ex = make_extractor("scancontext", model, R"({"rings": 20, "max_radius_m": 40})");  // 2 m rings
  LidarScan scan;
  for (int a = 0; a < 360; ++a) {  // ring 0 (1 m) all round; ring 5 (11 m) over azimuths [0, 90): 15 of 60 sectors
    const double az = (a + 0.5) * kPi / 180.0;
    scan.points.emplace_back(static_cast<float>(1.0 * std::cos(az)), static_cast<float>(1.0 * std::sin(az)), 0.0f);
  }
  const Descriptor d0 = ex->extract(scan);
  EXPECT_FLOAT_EQ(d0.q[0], 1.0f);
  LidarScan quarter;
  for (int a = 0; a < 90; ++a) {
    const double az = (a + 0.5) * kPi / 180.0;
    quarter.points.emplace_back(static_cast<float>(11.0 * std::cos(az)), static_cast<float>(11.0 * std::sin(az)), 0.0f);
  }
  const Descriptor d = ex->extract(quarter);
  for (int i = 0; i < 64; ++i) EXPECT_FLOAT_EQ(d.q[i], i == 5 ? 0.25f : 0.0f) << "ring " << i;
  ASSERT_EQ(d.code.size(), 20u * 60u);
  int occupied = 0;
  for (int j = 0; j < 60; ++j) occupied += d.code[static_cast<std::size_t>(5 * 60 + j)] == 1.0f;  // 2-D: occupancy
  EXPECT_EQ(occupied, 15);
}

// The two-stage fourier: its code is, per sector, (the max range of the sector's pixels) ^ profile_power (0 =
// empty), taken here from the range image directly; compare() = the definition in extractors.hpp, written out in
// double: the minimum over the circular shifts of the mean over the sectors valid in either of |a - b| (a sector
// valid in one only: its value).
double profile_distance(const std::vector<float>& a, const std::vector<float>& b) {
  const int S = static_cast<int>(a.size());
  double best = 1e300;
  for (int n = 0; n < S; ++n) {
    double sum = 0.0;
    int seen = 0;
    for (int j = 0; j < S; ++j) {
      const double x = a[static_cast<std::size_t>((j + n) % S)], y = b[static_cast<std::size_t>(j)];
      if (x > 0 || y > 0) {
        sum += x > 0 && y > 0 ? std::abs(x - y) : std::max(x, y);  // a sector one scan saw: its whole value
        ++seen;
      }
    }
    if (seen > 0) best = std::min(best, sum / seen);
  }
  return best;
}

TEST(Fourier, TwoStageCodeIsTheSectorProfileOfTheRangeImage) {
  for (const LidarModel& model : {LidarModel::vlp16_hires(), LidarModel::os1_32(), LidarModel::planar(180, 180, 80)})
    for (const double power : {1.0, 2.0}) {
      const auto ex =
          make_extractor("fourier", model, R"({"candidates": 40, "profile_power": )" + std::to_string(power) + "}");
      ASSERT_EQ(ex->rerank_candidates(), 40u);
      const test::Scene scene;
      const RangeImage im = ex->project(test::cast_scan(scene, model, 1.3, 0.4, 0.7));
      const Descriptor d = ex->extract(im);
      ASSERT_EQ(d.code.size(), 128u) << model.name;
      std::vector<double> want(128, 0.0);
      for (int r = 0; r < im.rows; ++r)
        for (int c = 0; c < im.cols; ++c)
          if (!im.empty_at(r, c)) {
            double& v = want[static_cast<std::size_t>(static_cast<long long>(c) * 128 / im.cols)];
            v = std::max(v, std::pow(static_cast<double>(im.at(r, c)), power));
          }
      int valid = 0;
      for (int s = 0; s < 128; ++s) {
        EXPECT_NEAR(d.code[static_cast<std::size_t>(s)], want[static_cast<std::size_t>(s)],
                    1e-6 * want[static_cast<std::size_t>(s)])
            << model.name << " " << s;
        valid += want[static_cast<std::size_t>(s)] > 0;
      }
      EXPECT_GT(valid, 32) << model.name;  // the scene fills the sectors (else the comparison above proves little)
      // The one-stage extractor has no code; q and w are the same either way.
      const Descriptor one = make_extractor("fourier", model, R"({"candidates": 0})")->extract(im);
      EXPECT_TRUE(one.code.empty());
      EXPECT_EQ(one.q, d.q);
      EXPECT_EQ(one.w, d.w);
    }
}

TEST(Fourier, TwoStageDistanceMatchesItsDefinition) {
  const LidarModel model = LidarModel::vlp16_hires();
  for (const double qp : {0.0, 0.25, 1.0}) {
    const auto ex = make_extractor("fourier", model, R"({"candidates": 20, "q_power": )" + std::to_string(qp) + "}");
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    for (int trial = 0; trial < 20; ++trial) {
      Descriptor a, b;
      a.code.resize(128);
      b.code.resize(128);
      for (auto& v : a.code) v = u(rng) < 1.0f ? 0.0f : u(rng) * u(rng);
      for (auto& v : b.code) v = u(rng) < 1.0f ? 0.0f : u(rng) * u(rng);
      for (int i = 0; i < 64; ++i) {
        a.q[i] = u(rng);
        b.q[i] = u(rng);
      }
      const double want = profile_distance(a.code, b.code) * std::pow((a.q - b.q).cast<double>().norm(), qp);
      EXPECT_NEAR(ex->compare(a, b).distance, want, 1e-5 * want) << trial;
      EXPECT_GT(ex->compare(a, b).distance, 0.0);
      // The reference turned by k sectors: profile distance 0, so compare() 0 whatever q says.
      const int k = (13 * trial + 5) % 128;
      Descriptor turned = b;
      for (int j = 0; j < 128; ++j)
        turned.code[static_cast<std::size_t>(j)] = a.code[static_cast<std::size_t>((j + k) % 128)];
      EXPECT_EQ(profile_distance(a.code, turned.code), 0.0);
      EXPECT_EQ(ex->compare(a, turned).distance, 0.0);
    }
    // Two empty profiles: ranked last. Against a full profile of 1: every sector costs 1.
    Descriptor e1, e2;
    e1.code.assign(128, 0.0f);
    EXPECT_EQ(ex->compare(e1, e1).distance, std::numeric_limits<double>::max());
    e2 = e1;
    e2.code.assign(128, 1.0f);
    EXPECT_NEAR(ex->compare(e1, e2).distance, std::pow((e1.q - e2.q).cast<double>().norm(), qp), 1e-12);
    Descriptor no_code;
    EXPECT_THROW(ex->compare(no_code, no_code), UsageError);
  }
}

TEST(Extractor, ParamsRoundTripAndErrors) {
  const LidarModel model = LidarModel::vlp16_hires();
  for (const auto& name : {"fourier", "scancontext", "histogram"}) {
    const auto a = make_extractor(name, model);
    const auto b = make_extractor(name, model, a->params_json());
    EXPECT_EQ(a->params_json(), b->params_json());
    EXPECT_EQ(a->name(), name);
  }
  const auto two = make_extractor("fourier", model, R"({"candidates": 7, "profile_power": 1.5, "q_power": 0})");
  EXPECT_EQ(make_extractor("fourier", model, two->params_json())->params_json(), two->params_json());
  EXPECT_EQ(make_extractor("fourier", model, two->params_json())->rerank_candidates(), 7u);
  const auto one = make_extractor("fourier", model, R"({"candidates": 0})");
  EXPECT_EQ(make_extractor("fourier", model, one->params_json())->rerank_candidates(), 0u);  // stays one-stage
  EXPECT_EQ(make_extractor("fourier", model)->rerank_candidates(), 80u);                     // the default
  EXPECT_THROW(make_extractor("fourier", model, R"({"candidates": -1})"), UsageError);
  EXPECT_THROW(make_extractor("fourier", model, R"({"profile_power": 0})"), UsageError);
  EXPECT_THROW(make_extractor("fourier", model, R"({"q_power": -0.1})"), UsageError);
  EXPECT_THROW(make_extractor("nope", model), UsageError);
  EXPECT_THROW(make_extractor("fourier", model, "{\"bands\": 3}"), UsageError);
  EXPECT_THROW(make_extractor("fourier", model, "{\"typo\": 1}"), UsageError);
  EXPECT_THROW(make_extractor("fourier", model, "not json"), UsageError);
  EXPECT_THROW(make_extractor("onnx", model, ""), UsageError);
  const auto f = make_extractor("fourier", model);
  RangeImage wrong;
  wrong.rows = 2;
  wrong.cols = 8;
  wrong.range.assign(16, 1.0f);
  EXPECT_THROW(f->extract(wrong), UsageError);
}

TEST(Extractor, EmptyScanGivesZeroDescriptor) {
  const auto ex = make_extractor("fourier", LidarModel::os1_32());
  const Descriptor d = ex->extract(LidarScan{});
  EXPECT_EQ(d.q.norm(), 0.0f);
  EXPECT_EQ(d.w.norm(), 0.0f);
}

}  // namespace
}  // namespace radiomap
