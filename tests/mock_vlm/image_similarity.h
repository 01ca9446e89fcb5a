// Image similarity for the mock VLM's recall answers: a small colour
// thumbnail per image, compared by mean absolute difference. Crude on
// purpose: the mock must be deterministic and explainable, not good.
//
// Thread-safety: pure functions.
#ifndef IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_
#define IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_

#include <optional>
#include <string_view>
#include <vector>

namespace iom::mock {

// 16x16 BGR thumbnail of an encoded image (JPEG/PNG), 768 bytes; nullopt if
// the bytes do not decode.
std::optional<std::vector<unsigned char>> Thumbnail(std::string_view encoded);

// Mean absolute per-channel difference, 0 (same) .. 255.
double ThumbnailDistance(const std::vector<unsigned char>& a,
                         const std::vector<unsigned char>& b);

}  // namespace iom::mock

#endif  // IOM_TESTS_MOCK_VLM_IMAGE_SIMILARITY_H_
