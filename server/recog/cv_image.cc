#include "server/recog/cv_image.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace iom::recog {

namespace {

int ReducedFlag(int scale) {
  switch (scale) {
    case 2:
      return cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return cv::IMREAD_REDUCED_COLOR_8;
    default:
      return cv::IMREAD_COLOR;
  }
}

// A reduced decode rounds up in libjpeg and down in OpenCV's resize of
// other formats: accept either.
bool SizeMatches(int decoded, int header, int scale) {
  return decoded == header / scale || decoded == (header + scale - 1) / scale;
}

}  // namespace

StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const ImageLimits& limits,
                              ImageInfo* info, int scale) {
  if (ReducedFlag(scale) == cv::IMREAD_COLOR) scale = 1;
  IOM_ASSIGN_OR_RETURN(ImageInfo inspected, InspectImage(bytes, limits));
  cv::Mat image;
  try {
    const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U,
                      const_cast<char*>(bytes.data()));
    // IGNORE_ORIENTATION: the header dimensions checked above stay the
    // decoded dimensions; robots send frames as the camera produced them.
    image =
        cv::imdecode(buf, ReducedFlag(scale) | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    return InvalidArgument(std::string(ImageFormatName(inspected.format)) +
                           ": decoder error: " + e.what());
  }
  if (image.empty()) {
    return InvalidArgument(std::string(ImageFormatName(inspected.format)) +
                           ": corrupt image data");
  }
  if (!SizeMatches(image.cols, inspected.width, scale) ||
      !SizeMatches(image.rows, inspected.height, scale)) {
    return InvalidArgument("decoded size differs from the header");
  }
  if (info != nullptr) *info = inspected;
  return image;
}

cv::Mat ShrinkToFit(const cv::Mat& image, int max_side) {
  const int longest = std::max(image.cols, image.rows);
  if (max_side <= 0 || longest <= max_side) return image;
  const double f = static_cast<double>(max_side) / longest;
  cv::Mat out;
  cv::resize(image, out,
             cv::Size(std::max(1, static_cast<int>(image.cols * f + 0.5)),
                      std::max(1, static_cast<int>(image.rows * f + 0.5))),
             0, 0, cv::INTER_AREA);
  return out;
}

StatusOr<std::string> EncodeJpeg(const cv::Mat& image, int quality) {
  std::vector<uchar> out;
  try {
    const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY,
                                     std::clamp(quality, 1, 100)};
    if (!cv::imencode(".jpg", image, out, params)) {
      return Internal("jpeg encoder failed");
    }
  } catch (const cv::Exception& e) {
    return Internal(std::string("jpeg encoder error: ") + e.what());
  }
  return std::string(out.begin(), out.end());
}

StatusOr<std::string> NormalizeToJpeg(std::string_view bytes, int max_side,
                                      int quality, const ImageLimits& limits) {
  IOM_ASSIGN_OR_RETURN(cv::Mat image, DecodeImage(bytes, limits, nullptr));
  try {
    return EncodeJpeg(ShrinkToFit(image, max_side), quality);
  } catch (const cv::Exception& e) {
    return Internal(std::string("resize error: ") + e.what());
  }
}

StatusOr<std::string> FrameThumbnail(std::string_view bytes, int width,
                                     int height, const ImageLimits& limits) {
  IOM_ASSIGN_OR_RETURN(cv::Mat image, DecodeImage(bytes, limits, nullptr, 8));
  try {
    cv::Mat gray, small;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    cv::resize(gray, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    return std::string(small.begin<uchar>(), small.end<uchar>());
  } catch (const cv::Exception& e) {
    return Internal(std::string("thumbnail error: ") + e.what());
  }
}

}  // namespace iom::recog
