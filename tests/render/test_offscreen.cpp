// The off-screen context renders a scene whose pixels are known analytically, with DISPLAY unset.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "common/test_util.hpp"
#include "radiomap/render/offscreen.hpp"
#include "radiomap/render/scene_check.hpp"

using namespace radiomap::render;

namespace {
::testing::AssertionResult has_colour(const Image& img, int x, int y, const unsigned char* rgb) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(img.at(x, y, c)) - int(rgb[c])) > 2)
      return ::testing::AssertionFailure() << "pixel (" << x << "," << y << ") = (" << int(img.at(x, y, 0)) << ","
                                           << int(img.at(x, y, 1)) << "," << int(img.at(x, y, 2)) << ")";
  return ::testing::AssertionSuccess();
}
}  // namespace

TEST(Offscreen, RunsWithoutDisplay) {
  ::unsetenv("DISPLAY");
  OffscreenContext ctx(64, 48);
  EXPECT_NE(ctx.gl_version().find("Mesa"), std::string::npos) << ctx.gl_version();
  EXPECT_FALSE(ctx.gl_renderer().empty());
}

TEST(Offscreen, UnitSquareLandsOnAnalyticPixels) {
  ::unsetenv("DISPLAY");
  const int W = 320, H = 240;
  const Image img = render_check_image(W, H);
  ASSERT_EQ(img.width, W);
  ASSERT_EQ(img.height, H);
  // Orthographic, parallel scale 1 => 1 m = H/2 px; the square spans [W/2 - H/4, W/2 + H/4] x [H/4, 3H/4].
  EXPECT_TRUE(has_colour(img, W / 2, H / 2, CheckScene::kSquare));
  EXPECT_TRUE(has_colour(img, W / 2 - H / 4 + 2, H / 4 + 2, CheckScene::kSquare));
  EXPECT_TRUE(has_colour(img, W / 2 + H / 4 - 2, 3 * H / 4 - 2, CheckScene::kSquare));
  EXPECT_TRUE(has_colour(img, W / 2 - H / 4 - 3, H / 2, CheckScene::kBackground));
  EXPECT_TRUE(has_colour(img, W / 2 + H / 4 + 3, H / 2, CheckScene::kBackground));
  EXPECT_TRUE(has_colour(img, W / 2, H / 4 - 3, CheckScene::kBackground));
  EXPECT_TRUE(has_colour(img, 1, 1, CheckScene::kBackground));
  // Count square pixels: the area must be (H/2)^2 within one pixel row/column on each edge.
  long count = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (img.at(x, y, 0) > 200 && img.at(x, y, 2) < 50) ++count;
  EXPECT_NEAR(double(count), double(H / 2) * (H / 2), 2.0 * H);
}

TEST(Offscreen, NonSquareAndLargeSizes) {
  const Image img = render_check_image(1920, 1080);
  EXPECT_TRUE(has_colour(img, 960, 540, CheckScene::kSquare));
  EXPECT_TRUE(has_colour(img, 960 - 270 - 4, 540, CheckScene::kBackground));
}

TEST(Offscreen, CheckSceneReportAndPngRoundTrip) {
  const auto path = (test_util::suite_dir("offscreen") / "check_scene.png").string();  // removed when all pass
  const auto rep = render_check_scene(path, 200, 100);
  EXPECT_TRUE(rep.ok) << rep.problem;
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 200);
  EXPECT_TRUE(has_colour(back, 100, 50, CheckScene::kSquare));
  EXPECT_TRUE(has_colour(back, 5, 50, CheckScene::kBackground));
}

TEST(Offscreen, RejectsBadSizes) {
  EXPECT_THROW(OffscreenContext(0, 10), radiomap::UsageError);
  EXPECT_THROW(OffscreenContext(10, -1), radiomap::UsageError);
}

// The checker used by `radiomap doctor` must reject what a broken GL stack produces.
TEST(Offscreen, CheckerRejectsBlankAndWrongImages) {
  Image blank;
  blank.width = 320;
  blank.height = 240;
  blank.pixels.assign(320 * 240 * 3, 0);
  EXPECT_FALSE(check_scene_pixels(blank).ok);
  Image good = render_check_image(320, 240);
  EXPECT_TRUE(check_scene_pixels(good).ok) << check_scene_pixels(good).problem;
  // Shift the picture 30 px right, as a wrong camera would: the checker must notice.
  Image shifted = good;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c) shifted.pixels[(y * 320 + x) * 3 + c] = good.at(x >= 30 ? x - 30 : 0, y, c);
  EXPECT_FALSE(check_scene_pixels(shifted).ok);
}
