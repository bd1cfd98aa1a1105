// radiomap's PNG files (render/png_codec.cpp, libpng directly) against OpenCV's imgcodecs, the peer that wrote them
// before: write_png must produce exactly the bytes cv::imwrite(IMWRITE_PNG_COMPRESSION 6) produces for the same
// pixels, and read_png must decode what cv::imread(IMREAD_COLOR) decodes, for the PNG kinds imread accepts.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/render/offscreen.hpp"

namespace fs = std::filesystem;
using radiomap::render::Image;

namespace {

fs::path dir() {
  static const fs::path d = test_util::fresh_dir("png");
  return d;
}

Image random_image(std::mt19937& rng, int channels) {
  Image im;
  im.width = 1 + static_cast<int>(rng() % 640);
  im.height = 1 + static_cast<int>(rng() % 480);
  im.channels = channels;
  im.pixels.resize(static_cast<std::size_t>(im.width) * im.height * channels);
  const bool noise = rng() % 2;
  for (std::size_t i = 0; i < im.pixels.size(); ++i)  // noise, or smooth bands (what views look like)
    im.pixels[i] = static_cast<std::uint8_t>(noise ? rng() : (i / 997 + (i % channels) * 40) % 256);
  return im;
}

TEST(Png, WritePngHasTheBytesOfOpenCvsImwrite) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 16; ++trial) {
    const int channels = trial % 4 == 3 ? 4 : 3;
    const Image im = random_image(rng, channels);
    const fs::path ours = dir() / "ours.png", peer = dir() / "opencv.png";
    radiomap::render::write_png(ours.string(), im);
    cv::Mat rgb(im.height, im.width, channels == 3 ? CV_8UC3 : CV_8UC4, const_cast<std::uint8_t*>(im.pixels.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, channels == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGRA);
    ASSERT_TRUE(cv::imwrite(peer.string(), bgr, {cv::IMWRITE_PNG_COMPRESSION, 6}));
    EXPECT_EQ(test_util::read_bytes(ours), test_util::read_bytes(peer))
        << "trial " << trial << ": " << im.width << " x " << im.height << " x " << channels;
  }
}

TEST(Png, ReadPngDecodesWhatImreadDecodes) {
  std::mt19937 rng(9);
  cv::Mat base(37, 53, CV_8UC3);
  cv::randu(base, 0, 256);
  cv::Mat gray, bgra, deep;
  cv::cvtColor(base, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(base, bgra, cv::COLOR_BGR2BGRA);
  for (int y = 0; y < bgra.rows; ++y)
    for (int x = 0; x < bgra.cols; ++x) bgra.at<cv::Vec4b>(y, x)[3] = static_cast<std::uint8_t>(rng());
  base.convertTo(deep, CV_16UC3, 257.0);
  int k = 0;
  for (const cv::Mat& m : {base, gray, bgra, deep}) {
    const fs::path p = dir() / ("kind" + std::to_string(k++) + ".png");
    ASSERT_TRUE(cv::imwrite(p.string(), m));
    const cv::Mat ref_bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
    cv::Mat ref;
    cv::cvtColor(ref_bgr, ref, cv::COLOR_BGR2RGB);
    const Image got = radiomap::render::read_png(p.string());
    ASSERT_EQ(got.width, ref.cols) << p;
    ASSERT_EQ(got.height, ref.rows) << p;
    ASSERT_EQ(got.channels, 3);
    EXPECT_TRUE(std::equal(got.pixels.begin(), got.pixels.end(), ref.data)) << p;
  }
}

TEST(Png, NotAPngIsInputErrorNamingTheFile) {
  const fs::path p = dir() / "not.png";
  test_util::write_text(p, "GIF89a but not really");
  const auto what = test_util::input_error_of([&] { radiomap::render::read_png(p.string()); });
  EXPECT_NE(what.find(p.string()), std::string::npos) << what;
  const fs::path cut = dir() / "cut.png";
  Image im;
  im.width = im.height = 64;
  im.channels = 3;
  im.pixels.assign(64 * 64 * 3, 200);
  radiomap::render::write_png(cut.string(), im);
  const std::string bytes = test_util::read_bytes(cut);
  test_util::write_text(cut, bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(test_util::input_error_of([&] { radiomap::render::read_png(cut.string()); }).find(cut.string()),
            std::string::npos);
}

}  // namespace
