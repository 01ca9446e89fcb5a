// Internal: optional CNN embedder, an ONNX model run with cv::dnn.
//
// The operator supplies the model file (an image classifier or descriptor
// network taking one NCHW 3-channel image). Its output, flattened and
// L2-normalised, is the KeyView embedding. The model is identified by a
// checksum of the file so keys from another model are never compared.
//
// Thread-safety: Embed may be called from several threads; cv::dnn::Net is
// not re-entrant, so forward passes are serialised by a mutex.
#ifndef IOM_SERVER_RECOG_EMBEDDER_H_
#define IOM_SERVER_RECOG_EMBEDDER_H_

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

struct EmbedderConfig {
  std::string model_path;
  int input_size = 224;  // square input, pixels
  // Per-channel RGB normalisation applied after scaling to [0,1]
  // (ImageNet statistics, what most exported backbones expect).
  float mean[3] = {0.485f, 0.456f, 0.406f};
  float stddev[3] = {0.229f, 0.224f, 0.225f};
};

class OnnxEmbedder {
 public:
  // Loads and probes the model (one forward pass on a blank image to learn
  // the embedding size). kNotFound when the file is missing,
  // kInvalidArgument when it is not a usable ONNX model.
  static StatusOr<std::unique_ptr<OnnxEmbedder>> Load(
      const EmbedderConfig& config);

  StatusOr<std::vector<float>> Embed(const cv::Mat& bgr) const;
  int dim() const { return dim_; }
  const std::string& id() const { return id_; }

 private:
  OnnxEmbedder(EmbedderConfig config, cv::dnn::Net net, std::string id);
  StatusOr<std::vector<float>> Forward(const cv::Mat& bgr) const;

  EmbedderConfig config_;
  mutable std::mutex mu_;
  mutable cv::dnn::Net net_;  // guarded by mu_
  std::string id_;
  int dim_ = 0;
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_EMBEDDER_H_
