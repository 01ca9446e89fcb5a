#include "server/recog/prepare.h"

#include <algorithm>
#include <ctime>
#include <opencv2/imgproc.hpp>
#include <string>

#include "server/recog/cv_image.h"
#include "server/recog/embedder.h"
#include "server/recog/features.h"
#include "server/recog/qr.h"
#include "server/recog/region.h"
#include "server/recog/shape_cue.h"

namespace iom::recog {
namespace {

// CPU time of the calling thread: what a stage costs on one core, whatever
// else the machine runs.
class Stopwatch {
 public:
  // Milliseconds since the last call (or construction).
  double Lap() {
    const double now = Now();
    const double ms = now - last_;
    last_ = now;
    return ms;
  }

 private:
  static double Now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
  }
  double last_ = Now();
};

// The decoded frame must keep this many pixels on the object's longest
// side: the working image and the key-view JPEG are made from it.
int NeededSide(const RecognizerConfig& config, const PrepareOptions& options) {
  return std::max(config.key.work_max_side,
                  options.key_view_jpeg ? config.key_view_jpeg_max_side : 0);
}

Status ComputeKey(const RegionCrop& crop, const RecognizerConfig& config,
                  const OnnxEmbedder* embedder, KeyView* key) {
  IOM_ASSIGN_OR_RETURN(cv::Mat work, ToWorkingImage(crop.image, config.key));
  cv::Mat mask;
  if (!crop.mask.empty()) {
    try {
      cv::resize(crop.mask, mask, work.size(), 0, 0, cv::INTER_NEAREST);
    } catch (const cv::Exception& e) {
      return Internal(std::string("region mask: ") + e.what());
    }
  }
  IOM_RETURN_IF_ERROR(ComputeBuiltinKey(work, config.key, key, mask));
  if (config.shape_cue) {
    try {
      key->shape = ShapeCue(work, mask);
    } catch (const cv::Exception& e) {
      return Internal(std::string("shape cue: ") + e.what());
    }
  }
  if (embedder != nullptr) {
    IOM_ASSIGN_OR_RETURN(key->embedding, embedder->Embed(work));
    key->embedder_id = embedder->id();
  }
  return Status::Ok();
}

}  // namespace

StatusOr<PreparedImage> PrepareFrame(std::string_view bytes,
                                     const PrepareOptions& options,
                                     const RecognizerConfig& config,
                                     const OnnxEmbedder* embedder) {
  PreparedImage out;
  Stopwatch watch;
  IOM_ASSIGN_OR_RETURN(const ImageInfo info,
                       InspectImage(bytes, config.limits));
  IOM_ASSIGN_OR_RETURN(const RegionPlan plan,
                       PlanRegion(options.region, info, config.limits));
  out.trace.decode_scale = DecodeScale(plan.box, NeededSide(config, options));
  IOM_ASSIGN_OR_RETURN(
      cv::Mat frame,
      DecodeImage(bytes, config.limits, &out.info, out.trace.decode_scale));
  out.trace.decode_ms = watch.Lap();
  // The whole frame: a tag may sit beside the object rather than on it.
  QrResult qr = FindQr(frame, options.qr.value_or(config.qr_mode));
  out.qr_payload = std::move(qr.payload);
  out.trace.qr_scanned = qr.scanned;
  out.trace.qr_decodes = qr.decodes;
  out.trace.qr_ms = watch.Lap();
  RegionCrop crop;
  try {
    crop = CropRegion(frame, out.trace.decode_scale, plan);
  } catch (const cv::Exception& e) {
    return Internal(std::string("region: ") + e.what());
  }
  IOM_RETURN_IF_ERROR(ComputeKey(crop, config, embedder, &out.key));
  out.trace.key_ms = watch.Lap();
  if (options.key_view_jpeg) {
    try {
      // With a region, what the key describes: re-preparing this JPEG
      // without a region gives about the same key.
      IOM_ASSIGN_OR_RETURN(
          out.key_view_jpeg,
          EncodeJpeg(ShrinkToFit(crop.image(crop.object),
                                 config.key_view_jpeg_max_side),
                     config.key_view_jpeg_quality));
    } catch (const cv::Exception& e) {
      return Internal(std::string("key view jpeg: ") + e.what());
    }
    out.trace.jpeg_ms = watch.Lap();
  }
  return out;
}

}  // namespace iom::recog
