// Frames as the memory flows use them: a posted image and its optional
// region (a detector's box or a mask), checked against the frame's size
// before anything is decoded or stored, and the recognizer's options for
// preparing it.
//
// Thread-safety: free functions without shared state.
#ifndef IOM_SERVER_MEMORY_FRAMES_H_
#define IOM_SERVER_MEMORY_FRAMES_H_

#include <optional>
#include <string>
#include <string_view>

#include "proto/api.h"
#include "proto/status.h"
#include "server/recog/image.h"
#include "server/recog/recognizer.h"

namespace iom::memory {

// A frame to check and prepare, with the field names its errors use.
struct FrameRef {
  std::string_view bytes;
  const std::optional<FrameRegion>* region = nullptr;  // may be null
  std::string field;         // "image", "frames[2]"
  std::string region_field;  // "region", "frames[2].region"
};

// The image gate (header only) and, when the frame has a region, that the
// region fits it. Image errors carry `field`; region errors are
// kInvalidArgument naming the region's field ("region.box.width").
StatusOr<recog::ImageInfo> InspectFrame(const FrameRef& frame,
                                        const recog::ImageLimits& limits);

// kInvalidArgument naming `field` when `region` is outside `frame`, empty,
// or a mask that is not a PNG of the frame's size.
Status CheckRegion(const FrameRegion& region, const recog::ImageInfo& frame,
                   const recog::ImageLimits& limits, const std::string& field);

// The recognizer's options for a frame: its region, the request's QR mode
// (the deployment's when absent) and whether the key-view JPEG is needed.
recog::PrepareOptions PrepareOptionsFor(const std::optional<FrameRegion>& region,
                                        std::optional<QrMode> qr,
                                        bool key_view_jpeg);

// Prepare with the frame's options; errors name the frame (or its region).
StatusOr<recog::PreparedImage> PrepareFrame(const recog::Recognizer& recognizer,
                                            const FrameRef& frame,
                                            std::optional<QrMode> qr,
                                            bool key_view_jpeg);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_FRAMES_H_
