#include "server/recog/prepare.h"

#include <string>

#include "server/recog/cv_image.h"
#include "server/recog/embedder.h"
#include "server/recog/features.h"
#include "server/recog/qr.h"

namespace iom::recog {

StatusOr<PreparedImage> PrepareFrame(std::string_view bytes,
                                     const PrepareOptions& options,
                                     const RecognizerConfig& config,
                                     const OnnxEmbedder* embedder) {
  PreparedImage out;
  IOM_ASSIGN_OR_RETURN(cv::Mat frame,
                       DecodeImage(bytes, config.limits, &out.info));
  IOM_ASSIGN_OR_RETURN(cv::Mat work, ToWorkingImage(frame, config.key));
  if (config.detect_qr) out.qr_payload = FindQr(frame);
  IOM_RETURN_IF_ERROR(ComputeBuiltinKey(work, config.key, &out.key));
  if (embedder != nullptr) {
    IOM_ASSIGN_OR_RETURN(out.key.embedding, embedder->Embed(work));
    out.key.embedder_id = embedder->id();
  }
  if (options.key_view_jpeg) {
    try {
      IOM_ASSIGN_OR_RETURN(
          out.key_view_jpeg,
          EncodeJpeg(ShrinkToFit(frame, config.key_view_jpeg_max_side),
                     config.key_view_jpeg_quality));
    } catch (const cv::Exception& e) {
      return Internal(std::string("key view jpeg: ") + e.what());
    }
  }
  return out;
}

}  // namespace iom::recog
