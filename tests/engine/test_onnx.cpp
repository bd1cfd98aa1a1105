// The "onnx" extractor against a reference: a tiny ONNX graph (Flatten) written byte by byte here, whose output
// is its input, so the expected (q, w) is the normalised range image itself.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "radiomap/descriptor.hpp"
#include "radiomap/error.hpp"

namespace radiomap {
namespace {

// Minimal protobuf writer: varints, length-delimited fields.
std::string varint(std::uint64_t v) {
  std::string s;
  while (v >= 0x80) {
    s.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  s.push_back(static_cast<char>(v));
  return s;
}
std::string field_varint(int field, std::uint64_t v) {
  return varint(static_cast<std::uint64_t>(field) << 3) + varint(v);
}
std::string field_bytes(int field, const std::string& b) {
  return varint((static_cast<std::uint64_t>(field) << 3) | 2) + varint(b.size()) + b;
}

// ValueInfoProto{name, type: TypeProto{tensor_type{elem_type FLOAT, shape{dims}}}}
std::string value_info(const std::string& name, const std::vector<int>& dims) {
  std::string shape;
  for (int d : dims) shape += field_bytes(1, field_varint(1, static_cast<std::uint64_t>(d)));
  const std::string tensor = field_varint(1, 1) + field_bytes(2, shape);
  return field_bytes(1, name) + field_bytes(2, field_bytes(1, tensor));
}

std::string flatten_model(int rows, int cols) {
  const std::string node =
      field_bytes(1, "x") + field_bytes(2, "y") + field_bytes(3, "flat") + field_bytes(4, "Flatten");
  const std::string graph = field_bytes(1, node) + field_bytes(2, "g") +
                            field_bytes(11, value_info("x", {1, 1, rows, cols})) +
                            field_bytes(12, value_info("y", {1, rows * cols}));
  const std::string opset = field_bytes(1, "") + field_varint(2, 13);
  return field_varint(1, 7) + field_bytes(8, opset) + field_bytes(7, graph);
}

TEST(OnnxExtractor, RunsAHandWrittenModel) {
  const std::string path = std::string(RADIOMAP_BINARY_DIR) + "/test-engine-flatten.onnx";
  {
    std::ofstream f(path, std::ios::binary);
    f << flatten_model(2, 64);
  }
  LidarModel model = LidarModel::vlp16_hires();
  model.rings = 2;
  model.azimuth_bins = 64;
  model.max_range_m = 100;
  const auto ex = make_extractor("onnx", model, "{\"model_path\": \"" + path + "\"}");
  EXPECT_EQ(ex->name(), "onnx");
  RangeImage img;
  img.rows = 2;
  img.cols = 64;
  img.range.resize(128);
  for (int c = 0; c < 64; ++c) {
    img.range[static_cast<std::size_t>(c)] = c == 5 ? RangeImage::kEmpty : 1.0f + static_cast<float>(c);
    img.range[static_cast<std::size_t>(64 + c)] = 10.0f + static_cast<float>((c * 7) % 13);
  }
  const Descriptor d = ex->extract(img);
  DescriptorVector q, w;
  for (int c = 0; c < 64; ++c) {
    q[c] = c == 5 ? 0.0f : (1.0f + static_cast<float>(c)) / 100.0f;
    w[c] = (10.0f + static_cast<float>((c * 7) % 13)) / 100.0f;
  }
  q.normalize();
  w.array() -= w.mean();
  w.normalize();
  EXPECT_LT((d.q - q).norm(), 1e-5);
  EXPECT_LT((d.w - w).norm(), 1e-5);
  EXPECT_THROW(make_extractor("onnx", model, "{\"model_path\": \"/nonexistent.onnx\"}"), UsageError);
  // A model whose output is not 128 values is refused at extraction.
  LidarModel wrong = model;
  wrong.azimuth_bins = 32;
  const std::string path2 = std::string(RADIOMAP_BINARY_DIR) + "/test-engine-flatten32.onnx";
  {
    std::ofstream f(path2, std::ios::binary);
    f << flatten_model(2, 32);
  }
  const auto ex2 = make_extractor("onnx", wrong, "{\"model_path\": \"" + path2 + "\"}");
  RangeImage small;
  small.rows = 2;
  small.cols = 32;
  small.range.assign(64, 5.0f);
  EXPECT_THROW(ex2->extract(small), UsageError);
  std::remove(path.c_str());
  std::remove(path2.c_str());
}

}  // namespace
}  // namespace radiomap
