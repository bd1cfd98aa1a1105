// "onnx": a learned (q, w) extractor read through OpenCV's dnn module (contract in reloc/extractors.hpp).
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {
namespace {

class OnnxExtractor final : public DescriptorExtractor {
 public:
  OnnxExtractor(const LidarModel& model, const OnnxConfig& cfg) : model_(model), cfg_(cfg) {
    try {
      net_ = cv::dnn::readNetFromONNX(cfg.model_path);
    } catch (const cv::Exception& e) {
      throw UsageError("onnx extractor: cannot read '" + cfg.model_path + "': " + e.what());
    }
    if (net_.empty()) throw UsageError("onnx extractor: '" + cfg.model_path + "' holds no network");
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  }
  std::string name() const override { return "onnx"; }
  std::string params_json() const override {
    nlohmann::json j;
    j["model_path"] = cfg_.model_path;
    return j.dump();
  }
  RangeImage project(const LidarScan& scan) const override { return project_to_range_image(scan, model_); }
  Descriptor extract(const RangeImage& image) const override {
    if (image.rows != model_.rings || image.cols != model_.azimuth_bins)
      throw UsageError("onnx::extract: range image size does not match the model '" + model_.name + "'");
    const int sizes[4] = {1, 1, image.rows, image.cols};
    cv::Mat blob(4, sizes, CV_32F);
    float* dst = blob.ptr<float>();
    const float inv = static_cast<float>(1.0 / model_.max_range_m);
    for (std::size_t i = 0; i < image.range.size(); ++i) dst[i] = image.range[i] < 0.0f ? 0.0f : image.range[i] * inv;
    cv::Mat out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      try {
        net_.setInput(blob);
        out = net_.forward().clone();
      } catch (const cv::Exception& e) {
        throw UsageError("onnx extractor: '" + cfg_.model_path + "' failed on a " + std::to_string(image.rows) + "x" +
                         std::to_string(image.cols) + " input: " + e.what());
      }
    }
    if (out.total() != 2 * static_cast<std::size_t>(kDescriptorDim) || out.depth() != CV_32F)
      throw UsageError("onnx extractor: '" + cfg_.model_path + "' outputs " + std::to_string(out.total()) +
                       " values, expected 128 float32 (q then w)");
    const float* o = out.ptr<float>();
    Descriptor d;
    for (int i = 0; i < kDescriptorDim; ++i) {
      d.q[i] = o[i];
      d.w[i] = o[kDescriptorDim + i];
    }
    if (d.q.norm() > 0) d.q.normalize();
    d.w.array() -= d.w.mean();
    if (d.w.norm() > 0) d.w.normalize();
    return d;
  }
  double yaw_between(const Descriptor& reference, const Descriptor& query) const override {
    return yaw_from_profiles(reference.w, query.w);
  }

 private:
  LidarModel model_;
  OnnxConfig cfg_;
  mutable std::mutex mutex_;
  mutable cv::dnn::Net net_;
};

}  // namespace

std::unique_ptr<DescriptorExtractor> make_onnx_extractor(const LidarModel& model, const OnnxConfig& cfg) {
  return std::make_unique<OnnxExtractor>(model, cfg);
}

}  // namespace radiomap::reloc
