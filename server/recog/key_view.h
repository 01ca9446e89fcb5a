// KeyView: the key φ(x) of one view of an object instance, and its blob.
//
// A key view holds what recognition compares: a global appearance
// descriptor (shortlisting and the colour half of the fused score), an
// optional CNN embedding when an ONNX model is configured, and local
// features (keypoint positions plus binary or byte descriptors) for
// geometric verification. Plain std types only, so the daemon can store and
// pass keys around without OpenCV.
//
// The blob written by EncodeKeyView is versioned and checksummed; it is what
// the store keeps in SQLite. A blob from another key format (another
// version, local-feature kind or embedder) decodes but is refused by
// Recognizer::AddView with kFailedPrecondition: recompute it from the stored
// key-view JPEG with Recognizer::Prepare.
//
// Thread-safety: value types.
#ifndef IOM_SERVER_RECOG_KEY_VIEW_H_
#define IOM_SERVER_RECOG_KEY_VIEW_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

// Which local-feature detector/descriptor produced KeyView::descriptors.
enum class LocalFeatureKind : uint8_t {
  kNone = 0,
  kOrb = 1,    // 32-byte binary, Hamming
  kAkaze = 2,  // 61-byte binary, Hamming
  kSift = 3,   // 128 bytes (SIFT values saturated to uint8), L2
};

std::string_view LocalFeatureKindName(LocalFeatureKind kind);
// Bytes per descriptor row for `kind` (0 for kNone).
int DescriptorBytes(LocalFeatureKind kind);

struct Keypoint {
  float x = 0, y = 0;  // pixels in the working image
  float size = 0;      // detector scale, pixels
  float angle = 0;     // degrees, -1 when the detector has none
};

struct KeyView {
  // Size of the working image the features were computed on.
  int width = 0;
  int height = 0;
  // Built-in global descriptor, L2-normalised, non-negative entries.
  std::vector<float> global;
  // CNN embedding from the configured ONNX model, L2-normalised; empty
  // without a model. `embedder_id` names the model that produced it, so keys
  // from different models are never compared.
  std::vector<float> embedding;
  std::string embedder_id;
  // Local features: keypoints[i] owns descriptor row i of `descriptors`
  // (DescriptorBytes(local_kind) bytes per row, row-major).
  LocalFeatureKind local_kind = LocalFeatureKind::kNone;
  std::vector<Keypoint> keypoints;
  std::vector<uint8_t> descriptors;
  // Edge-orientation cue (shape_cue.h), kShapeCueBytes bytes; empty in
  // blobs written before it existed (no second-cue evidence).
  std::vector<uint8_t> shape;
};

// How keys are computed. Keys compare only with keys of the same
// local_kind (and embedder); changing it means recomputing stored keys.
struct KeyConfig {
  LocalFeatureKind local_kind = LocalFeatureKind::kOrb;
  int max_features = 500;
  // The frame is shrunk so its longest side is at most work_max_side, and
  // small frames are enlarged until their shortest side is work_min_side:
  // detectors find few keypoints on a 128-pixel image.
  int work_max_side = 640;
  int work_min_side = 256;
};

// Version of the blob layout written by EncodeKeyView.
inline constexpr uint16_t kKeyViewBlobVersion = 1;

// Serialises a key view: magic "IOMK", version, fields, CRC-32 trailer.
std::string EncodeKeyView(const KeyView& key);

// Parses and validates a blob: magic, version, every length and count
// against the bytes present and sane caps, finite floats, CRC. Errors are
// kDataLoss (corrupt or truncated blob) or kFailedPrecondition (a version
// this build does not read).
StatusOr<KeyView> DecodeKeyView(std::string_view blob);

// The CRC-32 trailer of a blob (0 when too short): a fingerprint of its
// contents read without decoding. A saved compact index (recognizer.h)
// tells by it whether a stored blob is the one it indexed.
uint32_t KeyViewBlobCrc(std::string_view blob);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_KEY_VIEW_H_
