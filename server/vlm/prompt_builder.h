// Prompt builders: turn an encounter (distillation) or a recall shortlist
// (verification) into a ChoiceRequest, following the paper (§III-B/C): a
// vague instruction, the candidate set, hints, keyframes sampled evenly from
// the encounter and the executed action/op log.
//
// Inputs are plain std types so the builders do not depend on the task
// model; the caller maps its Task/Encounter onto them. The text format is
// fixed in prompt_format.h. Images are passed through as encoded bytes (JPEG
// or PNG, detected by magic bytes); resizing and re-encoding is the caller's
// business, since only it links an image codec.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_VLM_PROMPT_BUILDER_H_
#define IOM_SERVER_VLM_PROMPT_BUILDER_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "proto/procedure.h"
#include "proto/status.h"
#include "server/vlm/choice.h"

namespace iom::vlm {

// Caps that keep a prompt within a model's context and the request small.
struct PromptLimits {
  int max_keyframes = 6;          // frames sampled evenly, first and last kept
  int max_action_steps = 24;      // action rows sampled evenly
  int max_action_dims = 16;       // values shown per action row
  int max_operations = 64;        // op log entries shown (head + tail)
  int max_candidates = 32;        // distillation candidate set size
  int max_recall_candidates = 8;  // recall shortlist size
  size_t max_image_bytes = 4u << 20;
};

// An entry of the robot's op log is the shared iom::ExecutedOp
// (proto/procedure.h); an unknown outcome is shown without an arrow.

struct DistillationInput {
  std::string instruction;                           // "open the microwave"
  std::vector<std::vector<std::string>> candidates;  // 𝒦, op sequences
  std::string hints;                                 // may be empty
  std::vector<std::string> frames;                   // encoded, time order
  std::vector<std::vector<double>> actions;          // a_{1:T}, may be empty
  std::vector<ExecutedOp> operations;                // may be empty
};

struct RecallInput {
  std::string instruction;
  std::string query_image;                    // encoded first frame
  std::vector<std::string> candidate_images;  // one key view per candidate
};

// Builds the distillation question; the answer is an index into
// input.candidates. kInvalidArgument on an empty/oversized candidate set or
// an op name with a separator, whitespace or control character;
// kUnsupportedMedia / kPayloadTooLarge on a bad frame.
StatusOr<ChoiceRequest> BuildDistillationRequest(const DistillationInput& input,
                                                 const PromptLimits& limits);

// Builds the recall verification question; the answer is an index into
// input.candidate_images or none.
StatusOr<ChoiceRequest> BuildRecallRequest(const RecallInput& input,
                                           const PromptLimits& limits);

// Indices of `count` frames sampled evenly from `total` (all of them when
// total <= count), always including the first and the last.
std::vector<size_t> SampleEvenly(size_t total, size_t count);

// "image/jpeg" or "image/png" from the magic bytes, empty otherwise.
std::string_view DetectImageMime(std::string_view bytes);

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_PROMPT_BUILDER_H_
