// Image decoding and similarity for the mock VLM's recall answers: a small
// colour thumbnail per image, compared by mean absolute difference. Crude on
// purpose: the mock must be deterministic and explainable, not good.
//
// Decodes with libjpeg and libpng directly rather than OpenCV, whose
// imgcodecs drags in GDAL and ~140 shared libraries: the mock is started
// once per integration test and must come up in milliseconds.
//
// Thread-safety: pure functions.
#ifndef IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_
#define IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_

#include <optional>
#include <string_view>
#include <vector>

namespace iom::mock {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;  // row-major RGB, 3 bytes per pixel
};

// Decodes a JPEG or PNG (by magic bytes); nullopt if it does not decode or
// is larger than 8192x8192.
std::optional<RgbImage> DecodeImage(std::string_view encoded);

// 16x16 RGB thumbnail (768 bytes) by box averaging.
std::vector<unsigned char> Thumbnail(const RgbImage& image);

// Mean absolute per-channel difference, 0 (same) .. 255.
double ThumbnailDistance(const std::vector<unsigned char>& a,
                         const std::vector<unsigned char>& b);

}  // namespace iom::mock

#endif  // IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_
