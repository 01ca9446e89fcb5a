// MemoryConfig: the memory layer's settings and the single source of their
// defaults (the daemon's flags take theirs from MemoryConfig{}, see
// server/config.cc). The accept threshold is not here: the recognizer owns
// it (recog::RecognizerConfig::accept_threshold), and the memory reads it
// from the recognizer it borrows.
//
// Thread-safety: value type.
#ifndef IOM_SERVER_MEMORY_MEMORY_CONFIG_H_
#define IOM_SERVER_MEMORY_MEMORY_CONFIG_H_

#include <cstdint>
#include <string_view>

#include "proto/api.h"
#include "proto/status.h"
#include "server/distill/distiller.h"

namespace iom::memory {

enum class RecallVerifier { kNone, kVlm };
StatusOr<RecallVerifier> ParseRecallVerifier(std::string_view name);
std::string_view RecallVerifierName(RecallVerifier verifier);  // none | vlm

struct MemoryConfig {
  RequestLimits request_limits;
  // Add an encounter's frames as more key views of its instance when they
  // carry new information (recognition improves with use). The first frame
  // is keyed before the answer when the answer needs it; the others by a
  // "key_views" job after it.
  bool add_key_views = true;
  // At most this many of an encounter's frames get a full key, in all: the
  // first frame when the answer needs it, the others in the key_views job,
  // spread over the encounter, after a pre-filter (byte-identical repeats
  // and near-identical thumbnails are dropped first). The background work
  // per encounter is bounded, so it keeps up with the posts
  // (docs/reliability.md#ingest).
  int max_key_view_frames = 3;
  // Contradictions of one stored procedure before its key is reported
  // ambiguous (perceptual aliasing) instead of being flipped again.
  int ambiguity_threshold = 2;
  distill::VlmMode vlm_distill = distill::VlmMode::kFallback;
  RecallVerifier recall_verifier = RecallVerifier::kNone;
  int64_t recall_vlm_deadline_ms = 1500;
  int64_t distill_vlm_deadline_ms = 60'000;
  // Recall with the VLM verifier: fused = (1-w)*appearance + w*[VLM chose],
  // a hit when it reaches the recognizer's accept threshold.
  double vlm_recall_weight = 0.5;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_MEMORY_CONFIG_H_
