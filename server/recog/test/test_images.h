// Test helpers: the COIL copies in tests/data/coil and synthetic images.
#ifndef IOM_SERVER_RECOG_TEST_TEST_IMAGES_H_
#define IOM_SERVER_RECOG_TEST_TEST_IMAGES_H_

#include <opencv2/core.hpp>
#include <string>

namespace iom::recog::testing {

// Bytes of tests/data/coil/<name>.png, e.g. CoilBytes("obj1__0").
std::string CoilBytes(const std::string& name);

// A deterministic textured colour image.
cv::Mat TexturedImage(int width, int height, uint64_t seed);

// Encodes as ".png" or ".jpg".
std::string Encode(const cv::Mat& image, const std::string& ext);

}  // namespace iom::recog::testing

#endif  // IOM_SERVER_RECOG_TEST_TEST_IMAGES_H_
