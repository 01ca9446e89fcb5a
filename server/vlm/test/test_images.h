// Small JPEG test images, encoded with libjpeg (tests must not need the
// shared data set, and OpenCV's codecs are slow to load).
#ifndef IOM_SERVER_VLM_TEST_TEST_IMAGES_H_
#define IOM_SERVER_VLM_TEST_TEST_IMAGES_H_

#include <string>

namespace iom::vlm::testing {

// A 64x48 JPEG: a colour field (r, g, b) with a darker diagonal stripe, so
// that it is an ordinary photo-like image, not one flat colour.
std::string ColourJpeg(int r, int g, int b);

}  // namespace iom::vlm::testing

#endif  // IOM_SERVER_VLM_TEST_TEST_IMAGES_H_
