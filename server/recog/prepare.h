// Internal: the Prepare side of recognition — gate and decode a frame, look
// for a QR code, compute the key view and the key-view JPEG.
#ifndef IOM_SERVER_RECOG_PREPARE_H_
#define IOM_SERVER_RECOG_PREPARE_H_

#include <string_view>

#include "proto/status.h"
#include "server/recog/recognizer.h"

namespace iom::recog {

class OnnxEmbedder;

// Recognizer::Prepare. `embedder` may be null (built-in key only).
StatusOr<PreparedImage> PrepareFrame(std::string_view bytes,
                                     const PrepareOptions& options,
                                     const RecognizerConfig& config,
                                     const OnnxEmbedder* embedder);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_PREPARE_H_
