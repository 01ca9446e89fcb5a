// The image gate: every recall image and encounter frame passes
// InspectImage (magic bytes, header dimensions, truncation) before any
// decoder sees it, then NormalizeToJpeg decodes and re-encodes accepted
// ones for key views and VLM prompts.
#include <string_view>

#include "server/recog/image.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {

int FuzzImage(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  recog::ImageLimits limits;
  StatusOr<recog::ImageInfo> info = recog::InspectImage(bytes, limits);
  if (!info.ok()) return 0;
  IOM_FUZZ_CHECK(info->width > 0 && info->height > 0);
  IOM_FUZZ_CHECK(info->width <= limits.max_width &&
                 info->height <= limits.max_height);
  // Decode only what is small enough to keep the fuzzer fast; the gate's
  // own limits are what the daemon applies.
  recog::ImageLimits small;
  small.max_width = 512;
  small.max_height = 512;
  small.max_pixels = 512 * 512;
  StatusOr<std::string> jpeg = recog::NormalizeToJpeg(bytes, 64, 80, small);
  if (jpeg.ok()) {
    StatusOr<recog::ImageInfo> out = recog::InspectImage(*jpeg, limits);
    IOM_FUZZ_CHECK(out.ok() && out->format == recog::ImageFormat::kJpeg);
    IOM_FUZZ_CHECK(out->width <= 64 && out->height <= 64);
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzImage)
