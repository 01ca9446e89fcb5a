#include "server/recog/embedder.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <opencv2/imgproc.hpp>

#include "server/recog/checksum.h"

namespace iom::recog {

OnnxEmbedder::OnnxEmbedder(EmbedderConfig config, cv::dnn::Net net,
                           std::string id)
    : config_(std::move(config)), net_(std::move(net)), id_(std::move(id)) {}

StatusOr<std::unique_ptr<OnnxEmbedder>> OnnxEmbedder::Load(
    const EmbedderConfig& config) {
  std::ifstream in(config.model_path, std::ios::binary);
  if (!in) {
    return NotFound("onnx model " + config.model_path + ": cannot open file");
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  if (config.input_size < 16 || config.input_size > 1024) {
    return InvalidArgument("onnx input size must be within 16..1024");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return InvalidArgument("onnx model " + config.model_path +
                           ": not a loadable ONNX model: " + e.what());
  }
  if (net.empty()) {
    return InvalidArgument("onnx model " + config.model_path + ": empty net");
  }
  char id[32];
  std::snprintf(id, sizeof(id), "onnx-%08x-%zu", Crc32(bytes), bytes.size());
  std::unique_ptr<OnnxEmbedder> e(new OnnxEmbedder(config, std::move(net), id));
  StatusOr<std::vector<float>> probe = e->Forward(
      cv::Mat(config.input_size, config.input_size, CV_8UC3, cv::Scalar(128)));
  if (!probe.ok()) {
    return InvalidArgument(
        "onnx model " + config.model_path +
        ": probe forward pass failed: " + probe.status().message());
  }
  e->dim_ = static_cast<int>(probe->size());
  return e;
}

StatusOr<std::vector<float>> OnnxEmbedder::Embed(const cv::Mat& bgr) const {
  IOM_ASSIGN_OR_RETURN(std::vector<float> v, Forward(bgr));
  if (static_cast<int>(v.size()) != dim_) {
    return Internal("onnx embedding size changed between calls");
  }
  return v;
}

StatusOr<std::vector<float>> OnnxEmbedder::Forward(const cv::Mat& bgr) const {
  cv::Mat out;
  try {
    const int s = config_.input_size;
    cv::Mat blob = cv::dnn::blobFromImage(bgr, 1.0 / 255, cv::Size(s, s),
                                          cv::Scalar(), /*swapRB=*/true,
                                          /*crop=*/false, CV_32F);
    for (int c = 0; c < 3; ++c) {
      cv::Mat plane(s, s, CV_32F, blob.ptr<float>(0, c));
      plane = (plane - config_.mean[c]) / config_.stddev[c];
    }
    std::lock_guard<std::mutex> lock(mu_);
    net_.setInput(blob);
    out = net_.forward().clone();
  } catch (const cv::Exception& e) {
    return InvalidArgument(std::string("onnx forward: ") + e.what());
  }
  if (out.depth() != CV_32F || out.total() == 0 || out.total() > 16384) {
    return InvalidArgument("onnx output must be 1..16384 floats");
  }
  std::vector<float> v(out.ptr<float>(), out.ptr<float>() + out.total());
  double norm = 0;
  for (float x : v) {
    if (!std::isfinite(x)) return InvalidArgument("onnx output not finite");
    norm += double{x} * x;
  }
  if (norm > 0) {
    for (float& x : v) x = static_cast<float>(x / std::sqrt(norm));
  }
  return v;
}

}  // namespace iom::recog
