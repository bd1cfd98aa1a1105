#pragma once
/// @file png_codec.hpp
/// PNG files through libpng directly (render-internal; the public calls are write_png/read_png in offscreen.hpp
/// and the views' own writer in canvas.cpp).
///
/// radiomap wrote its PNGs through OpenCV's imgcodecs before. That module links about a hundred further
/// libraries (GDAL, GDCM, poppler, HDF5, ...) whose loading and relocation cost every `radiomap` call, whatever
/// its subcommand, about half of its start-up time (BENCHMARKS.md, "Start-up"). The encoder here makes the calls
/// OpenCV 4.6's PNG encoder makes for `imwrite(path, image, {IMWRITE_PNG_COMPRESSION, level})` (zlib `level`,
/// default strategy, libpng's default filters, 8-bit, no interlace), so the files keep their bytes; a test
/// compares them with cv::imwrite's.
#include <cstddef>
#include <cstdint>
#include <string>

namespace radiomap::render::detail {

/// Encodes 8-bit pixels (`channels` 3 or 4, rows `row_stride` bytes apart; BGR(A) order when `bgr`, else RGB(A))
/// as a PNG byte string. Throws UsageError on inconsistent arguments, IoError if libpng fails.
std::string encode_png(const std::uint8_t* pixels, int width, int height, int channels, std::size_t row_stride,
                       bool bgr, int level);

/// A decoded PNG as 8-bit RGB rows (alpha dropped, grey expanded, 16-bit reduced), tightly packed.
struct DecodedPng {
  int width = 0;
  int height = 0;
  std::string rgb;  ///< width * height * 3 bytes
};

/// Decodes the PNG file at `path`. Throws InputError naming the file when it is not a readable PNG.
DecodedPng read_png_rgb(const std::string& path);

}  // namespace radiomap::render::detail
