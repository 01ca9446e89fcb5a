// What a request may say about one camera frame besides its bytes: where
// the object is in it, and whether to look for a QR code. One vocabulary
// from the wire (proto/api) through the memory layer to the recognizer
// (server/recog), which computes the key on the region.
#ifndef IOM_PROTO_FRAME_H_
#define IOM_PROTO_FRAME_H_

#include <optional>
#include <string>
#include <string_view>

namespace iom {

// Where in a frame the object is, when the robot already knows (a
// detector's box, a segmentation mask): the key is computed on it, the rest
// of the frame is at most context. Exactly one of box and mask_png is set.
// proto/api checks only its shape; whether it fits the frame needs the
// frame's size and is checked where the frame is decoded.
struct FrameRegion {
  // Pixels of the frame as sent; fractional boxes are widened to whole
  // pixels.
  struct Box {
    int x = 0;
    int y = 0;
    int width = 0;
    int height = 0;
  };
  std::optional<Box> box = std::nullopt;
  // A PNG of the frame's size (any bit depth, grey or colour); nonzero
  // pixels are the object.
  std::string mask_png = {};
};

// Whether to look for a QR code (an explicit key an operator may tag
// objects with) in a frame. kAuto runs a cheap finder-pattern scan and the
// decoder only where three finder patterns form a plausible code; kAlways
// also runs the decoder where the scan found nothing (~100 ms more); kNever
// runs neither. The deployment's default unless the request says.
enum class QrMode { kNever, kAuto, kAlways };
// "never", "auto", "always".
std::string_view QrModeName(QrMode mode);
std::optional<QrMode> ParseQrMode(std::string_view name);

}  // namespace iom

#endif  // IOM_PROTO_FRAME_H_
