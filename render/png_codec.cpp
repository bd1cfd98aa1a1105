// PNG encode/decode on libpng (png_codec.hpp).
#include "png_codec.hpp"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "radiomap/error.hpp"

namespace radiomap::render::detail {
namespace {

void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}

void no_flush(png_structp) {}

void on_error(png_structp png, png_const_charp message) {
  std::snprintf(static_cast<char*>(png_get_error_ptr(png)), 200, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

/// The libpng part, kept free of C++ objects with destructors between setjmp and a longjmp out of libpng.
/// Returns false when libpng reported an error (its message in `error`, at most 199 characters).
bool encode(const std::uint8_t* pixels, int width, int height, int channels, std::size_t row_stride, bool bgr,
            int level, png_bytep* rows, std::string* out, char* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, out, append_bytes, no_flush);
  // What OpenCV 4.6's PngEncoder sets for IMWRITE_PNG_COMPRESSION: the zlib level and the default strategy;
  // filters stay libpng's default choice.
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bgr) png_set_bgr(png);
  for (int y = 0; y < height; ++y) rows[y] = const_cast<png_bytep>(pixels + static_cast<std::size_t>(y) * row_stride);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

/// Reads the PNG as 8-bit RGB the way cv::imread(IMREAD_COLOR) does (16-bit reduced, alpha stripped, palette and
/// grey expanded). Same setjmp discipline as encode().
bool decode(std::FILE* f, int* width, int* height, std::string* rgb, char* error) {
  png_byte sig[8];
  if (std::fread(sig, 1, 8, f) != 8 || png_sig_cmp(sig, 0, 8) != 0) {
    std::snprintf(error, 200, "no PNG signature");
    return false;
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  // volatile: it is set after setjmp, and a non-volatile local changed between setjmp and longjmp has an
  // indeterminate value after the jump (it read as null under -O1: the rows leaked on every bad PNG, LeakSanitizer).
  std::vector<png_bytep>* volatile rows = nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    delete rows;
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info), type = png_get_color_type(png, info);
  if (w == 0 || h == 0 || w > 65535 || h > 65535) png_error(png, "image size out of range");
  if (depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  rgb->assign(static_cast<std::size_t>(w) * h * 3, '\0');
  rows = new std::vector<png_bytep>(h);
  for (png_uint_32 y = 0; y < h; ++y) (*rows)[y] = reinterpret_cast<png_bytep>(&(*rgb)[std::size_t(y) * w * 3]);
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  delete rows;
  png_destroy_read_struct(&png, &info, nullptr);
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  return true;
}

}  // namespace

std::string encode_png(const std::uint8_t* pixels, int width, int height, int channels, std::size_t row_stride,
                       bool bgr, int level) {
  if (!pixels || width <= 0 || height <= 0 || (channels != 3 && channels != 4) ||
      row_stride < static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) || level < 0 || level > 9)
    throw UsageError("encode_png: inconsistent image (" + std::to_string(width) + " x " + std::to_string(height) +
                     " x " + std::to_string(channels) + ")");
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  std::string out;
  out.reserve(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 4 + 1024);
  char error[200] = "";
  if (!encode(pixels, width, height, channels, row_stride, bgr, level, rows.data(), &out, error))
    throw IoError(std::string("PNG encoder: ") + (error[0] ? error : "out of memory"));
  return out;
}

DecodedPng read_png_rgb(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  DecodedPng out;
  char error[200] = "";
  const bool ok = decode(f, &out.width, &out.height, &out.rgb, error);
  std::fclose(f);
  if (!ok) throw InputError(path, std::string("not a readable PNG (") + error + ")");
  return out;
}

}  // namespace radiomap::render::detail
