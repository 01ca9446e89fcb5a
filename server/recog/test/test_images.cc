#include "server/recog/test/test_images.h"

#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace iom::recog::testing {

std::string CoilBytes(const std::string& name) {
  const std::string path =
      std::string(IOM_SOURCE_DIR) + "/tests/data/coil/" + name + ".png";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("missing test image " + path);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}

cv::Mat TexturedImage(int width, int height, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(90, 120, 150));
  for (int i = 0; i < 60; ++i) {
    const cv::Point p(rng.uniform(0, width), rng.uniform(0, height));
    const cv::Scalar c(rng.uniform(0, 256), rng.uniform(0, 256),
                       rng.uniform(0, 256));
    if (i % 2 == 0) {
      cv::circle(img, p, rng.uniform(4, 30), c, cv::FILLED);
    } else {
      cv::rectangle(img, p,
                    p + cv::Point(rng.uniform(5, 40), rng.uniform(5, 40)), c,
                    cv::FILLED);
    }
  }
  return img;
}

std::string Encode(const cv::Mat& image, const std::string& ext) {
  std::vector<uchar> buf;
  cv::imencode(ext, image, buf);
  return std::string(buf.begin(), buf.end());
}

}  // namespace iom::recog::testing
