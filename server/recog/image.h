// Image gate: what the daemon accepts as a camera frame, checked before any
// pixel is decoded.
//
// Only JPEG and PNG are accepted (by magic bytes, whatever a client claims).
// Dimensions come from the file header and are bounded before the decoder
// allocates anything, and a file cut short (a JPEG with no EOI marker, a PNG
// whose chunks stop before IEND) is rejected instead of decoded into a
// half-grey picture. Nothing here includes OpenCV; decoding happens behind
// this interface and every decoder exception becomes a Status.
//
// Thread-safety: free functions without shared state; safe to call
// concurrently.
#ifndef IOM_SERVER_RECOG_IMAGE_H_
#define IOM_SERVER_RECOG_IMAGE_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "proto/status.h"

namespace iom::recog {

// Caps applied to every image before decoding.
struct ImageLimits {
  size_t max_bytes = 16u << 20;
  int max_width = 8192;
  int max_height = 8192;
  int64_t max_pixels = 40'000'000;
};

enum class ImageFormat { kJpeg, kPng };

// "jpeg" or "png".
std::string_view ImageFormatName(ImageFormat format);

struct ImageInfo {
  ImageFormat format = ImageFormat::kJpeg;
  int width = 0;
  int height = 0;
};

// Identifies the format by magic bytes and reads the dimensions from the
// header, without decoding. Errors:
//   kInvalidArgument   empty input, truncated or corrupt header/structure,
//                      zero dimensions
//   kUnsupportedMedia  not JPEG/PNG (GIF, BMP, WebP, TIFF, anything else)
//   kPayloadTooLarge   bytes, width, height or pixel count over `limits`
StatusOr<ImageInfo> InspectImage(std::string_view bytes,
                                 const ImageLimits& limits);

// Decodes an accepted image and re-encodes it as a baseline JPEG whose
// longest side is at most `max_side` (never upscaled), `quality` in 1..100.
// Used for stored key views and VLM prompts. Same errors as InspectImage,
// plus kInvalidArgument when the decoder rejects the data.
StatusOr<std::string> NormalizeToJpeg(std::string_view bytes, int max_side,
                                      int quality, const ImageLimits& limits);

// A tiny grayscale picture of the whole frame, `width` x `height` bytes
// row by row, decoded at 1/8 scale (a JPEG is then mostly not decoded at
// all): cheap enough to tell near-identical frames apart before keying
// them. Same errors as NormalizeToJpeg.
StatusOr<std::string> FrameThumbnail(std::string_view bytes, int width,
                                     int height, const ImageLimits& limits);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_IMAGE_H_
