#include "tests/mock_vlm/image_similarity.h"

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace iom::mock {

std::optional<std::vector<unsigned char>> Thumbnail(std::string_view encoded) {
  if (encoded.empty()) return std::nullopt;
  const cv::Mat buffer(1, static_cast<int>(encoded.size()), CV_8UC1,
                       const_cast<char*>(encoded.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (image.empty()) return std::nullopt;
  cv::Mat small;
  cv::resize(image, small, cv::Size(16, 16), 0, 0, cv::INTER_AREA);
  return std::vector<unsigned char>(small.datastart, small.dataend);
}

double ThumbnailDistance(const std::vector<unsigned char>& a,
                         const std::vector<unsigned char>& b) {
  if (a.size() != b.size() || a.empty()) return 255.0;
  long total = 0;
  for (size_t i = 0; i < a.size(); ++i) total += std::abs(a[i] - b[i]);
  return static_cast<double>(total) / static_cast<double>(a.size());
}

}  // namespace iom::mock
