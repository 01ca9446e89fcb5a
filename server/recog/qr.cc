#include "server/recog/qr.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <utility>
#include <vector>

#include "server/recog/cv_image.h"
#ifdef IOM_HAVE_WECHAT_QRCODE
#include <opencv2/wechat_qrcode.hpp>
#endif

namespace iom::recog {
namespace {

// The finder-pattern search is the per-frame cost of QR support (most
// frames carry no code), so it runs on a reduced grey image; only a frame
// with a candidate pays for decoding, on a full-resolution crop.
constexpr int kQrSearchSide = 480;

std::string DecodeQrCrop(const cv::Mat& crop) {
#ifdef IOM_HAVE_WECHAT_QRCODE
  // Debian's cv::QRCodeDetector is built without its decoder (quirc).
  cv::wechat_qrcode::WeChatQRCode decoder;
  for (std::string& payload : decoder.detectAndDecode(crop)) {
    if (!payload.empty()) return std::move(payload);
  }
  return "";
#else
  cv::QRCodeDetector decoder;
  return decoder.detectAndDecode(crop);
#endif
}

}  // namespace

// Detectors are made per call: they are not documented as re-entrant and
// cost microseconds to construct.
std::optional<std::string> FindQr(const cv::Mat& bgr) {
  try {
    cv::Mat gray;
    cv::cvtColor(ShrinkToFit(bgr, kQrSearchSide), gray, cv::COLOR_BGR2GRAY);
    const double scale = static_cast<double>(bgr.cols) / gray.cols;
    cv::QRCodeDetector finder;
    std::vector<cv::Point2f> corners;
    if (!finder.detect(gray, corners) || corners.size() != 4) {
      return std::nullopt;
    }
    for (cv::Point2f& p : corners) p *= scale;
    cv::Rect box = cv::boundingRect(corners);
    const int margin = std::max(box.width, box.height) / 4 + 8;
    box = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin,
                   box.height + 2 * margin) &
          cv::Rect(0, 0, bgr.cols, bgr.rows);
    // The decoder's cost grows with the crop; 400 px still leaves 3 px per
    // module for codes up to version 15.
    std::string payload = DecodeQrCrop(ShrinkToFit(bgr(box), 400));
    if (!payload.empty()) return payload;
  } catch (const cv::Exception&) {
    // A detector failure means no readable code, not a bad frame.
  }
  return std::nullopt;
}

}  // namespace iom::recog
