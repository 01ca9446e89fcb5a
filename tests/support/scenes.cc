#include "tests/support/scenes.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace iom::testing {

std::string SceneJpeg(int seed, int view, int width, int height) {
  std::mt19937 rng(seed);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(200, 200, 200));
  for (int i = 0; i < 60; ++i) {
    cv::Point p(rng() % width, rng() % height);
    cv::Scalar c(rng() % 256, rng() % 256, rng() % 256);
    if (i % 3 == 0) {
      cv::circle(img, p, 10 + rng() % 40, c, -1);
    } else if (i % 3 == 1) {
      cv::rectangle(img, p, p + cv::Point(20 + rng() % 60, 20 + rng() % 60), c,
                    -1);
    } else {
      cv::putText(img, std::to_string(rng() % 1000), p,
                  cv::FONT_HERSHEY_SIMPLEX, 1.5, c, 3);
    }
  }
  cv::Mat warped;
  const cv::Mat shift =
      (cv::Mat_<double>(2, 3) << 1, 0, view * 6, 0, 1, view * 4);
  cv::warpAffine(img, warped, shift, img.size(), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  warped.convertTo(warped, -1, 1.0 + 0.05 * view, 5.0 * view);
  std::vector<uchar> buf;
  cv::imencode(".jpg", warped, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
  return std::string(buf.begin(), buf.end());
}

}  // namespace iom::testing
