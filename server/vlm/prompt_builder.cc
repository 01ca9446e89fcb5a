#include "server/vlm/prompt_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "server/vlm/prompt_format.h"

namespace iom::vlm {
namespace {

constexpr size_t kMaxOpNameLength = 128;

// Prompt lines are the mock's and the model's structure, so free text from
// the task file must not be able to start a new line.
std::string FoldLine(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    out.push_back(u < 0x20 || u == 0x7f ? ' ' : c);
  }
  const size_t first = out.find_first_not_of(' ');
  if (first == std::string::npos) return "";
  const size_t last = out.find_last_not_of(' ');
  return out.substr(first, last - first + 1);
}

Status ValidateOpName(std::string_view op) {
  if (op.empty()) return InvalidArgument("vlm prompt: empty operation name");
  if (op.size() > kMaxOpNameLength) {
    return InvalidArgument("vlm prompt: operation name too long");
  }
  for (char c : op) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f || c == ',') {
      return InvalidArgument("vlm prompt: operation name '" + FoldLine(op) +
                             "' contains a separator or control character");
    }
  }
  return Status::Ok();
}

StatusOr<std::string> CheckImage(std::string_view bytes,
                                 const PromptLimits& limits,
                                 std::string_view what) {
  if (bytes.size() > limits.max_image_bytes) {
    return Status(StatusCode::kPayloadTooLarge,
                  "vlm prompt: " + std::string(what) + " exceeds " +
                      std::to_string(limits.max_image_bytes) + " bytes");
  }
  const std::string_view mime = DetectImageMime(bytes);
  if (mime.empty()) {
    return Status(StatusCode::kUnsupportedMedia,
                  "vlm prompt: " + std::string(what) + " is not JPEG or PNG");
  }
  return std::string(mime);
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

std::string JoinOps(const std::vector<std::string>& ops) {
  std::string out;
  for (size_t i = 0; i < ops.size(); ++i) {
    if (i > 0) out += format::kOpSeparator;
    out += ops[i];
  }
  return out;
}

Status AppendCandidates(const std::vector<std::vector<std::string>>& cands,
                        const PromptLimits& limits, std::string* out) {
  if (cands.empty()) return InvalidArgument("vlm prompt: no candidates");
  if (cands.size() > static_cast<size_t>(limits.max_candidates)) {
    return InvalidArgument("vlm prompt: more than " +
                           std::to_string(limits.max_candidates) +
                           " candidates");
  }
  *out +=
      std::string(format::kCandidates) + std::to_string(cands.size()) + "):\n";
  for (size_t i = 0; i < cands.size(); ++i) {
    if (cands[i].empty()) return InvalidArgument("vlm prompt: empty candidate");
    for (const std::string& op : cands[i]) {
      IOM_RETURN_IF_ERROR(ValidateOpName(op));
    }
    *out += "[" + std::to_string(i) + "] " + JoinOps(cands[i]) + "\n";
  }
  return Status::Ok();
}

StatusOr<std::string> OpLine(size_t position, const ExecutedOp& op) {
  IOM_RETURN_IF_ERROR(ValidateOpName(op.op));
  std::string line = std::to_string(position + 1) + ". " + op.op;
  switch (op.outcome) {
    case Outcome::kSucceeded:
    case Outcome::kFailed:
      line += std::string(format::kOutcomeArrow) +
              std::string(OutcomeName(op.outcome));
      break;
    case Outcome::kUnknown:
      break;
    default:  // not one of the enumerators (a corrupt value)
      return InvalidArgument("vlm prompt: unknown outcome " +
                             std::to_string(static_cast<int>(op.outcome)));
  }
  return line + "\n";
}

// Keeps the head (the probe that revealed the state) and a longer tail (the
// procedure the robot finished with) when the log is over the cap.
Status AppendOperations(const std::vector<ExecutedOp>& ops,
                        const PromptLimits& limits, std::string* out) {
  const size_t n = ops.size();
  const size_t cap = static_cast<size_t>(std::max(limits.max_operations, 1));
  if (n == 0) {
    *out += std::string(format::kOperations) +
            std::string(format::kNoneReported) + "\n";
    return Status::Ok();
  }
  const size_t shown = std::min(n, cap);
  const size_t head = n <= cap ? n : cap / 4;
  const size_t tail_start = n - (shown - head);
  *out += std::string(format::kOperations) + " (" + std::to_string(n) +
          " reported, " + std::to_string(shown) + " shown):\n";
  for (size_t i = 0; i < n; ++i) {
    if (i >= head && i < tail_start) {
      if (i == head) {
        *out += "... " + std::to_string(tail_start - head) +
                " operations omitted ...\n";
      }
      continue;
    }
    IOM_ASSIGN_OR_RETURN(std::string line, OpLine(i, ops[i]));
    *out += line;
  }
  return Status::Ok();
}

void AppendActions(const std::vector<std::vector<double>>& actions,
                   const PromptLimits& limits, std::string* out) {
  if (actions.empty()) {
    *out += std::string(format::kActions) + std::string(format::kNoneReported) +
            "\n";
    return;
  }
  size_t dims = 0;
  for (const auto& row : actions) dims = std::max(dims, row.size());
  const std::vector<size_t> rows =
      SampleEvenly(actions.size(),
                   static_cast<size_t>(std::max(limits.max_action_steps, 1)));
  *out += std::string(format::kActions) + " (" +
          std::to_string(actions.size()) + " steps x " + std::to_string(dims) +
          " dims, " + std::to_string(rows.size()) + " steps shown):\n";
  const size_t max_dims =
      static_cast<size_t>(std::max(limits.max_action_dims, 1));
  for (size_t r : rows) {
    const std::vector<double>& row = actions[r];
    std::string line = "t=" + std::to_string(r) + ":";
    const size_t n = std::min(row.size(), max_dims);
    for (size_t d = 0; d < n; ++d) line += " " + FormatNumber(row[d]);
    if (row.size() > n) {
      line += " ... (+" + std::to_string(row.size() - n) + " dims)";
    }
    *out += line + "\n";
  }
}

// One labelled image part per sampled frame, in time order.
Status AppendKeyframes(const std::vector<std::string>& frames,
                       const std::vector<size_t>& keyframes,
                       const PromptLimits& limits,
                       std::vector<ContentPart>* parts) {
  const std::string total = std::to_string(frames.size());
  for (size_t j = 0; j < keyframes.size(); ++j) {
    const std::string& frame = frames[keyframes[j]];
    const std::string index = std::to_string(keyframes[j]);
    IOM_ASSIGN_OR_RETURN(std::string mime,
                         CheckImage(frame, limits, "frame " + index));
    parts->push_back(ContentPart::Text("Keyframe " + std::to_string(j + 1) +
                                       ": frame " + index + " of " + total));
    parts->push_back(ContentPart::Image(frame, std::move(mime)));
  }
  return Status::Ok();
}

}  // namespace

std::string_view DetectImageMime(std::string_view bytes) {
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
      static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF) {
    return "image/jpeg";
  }
  constexpr std::string_view kPng("\x89PNG\r\n\x1a\n", 8);
  if (bytes.substr(0, kPng.size()) == kPng) return "image/png";
  return {};
}

std::vector<size_t> SampleEvenly(size_t total, size_t count) {
  std::vector<size_t> out;
  if (total == 0 || count == 0) return out;
  if (total <= count) {
    for (size_t i = 0; i < total; ++i) out.push_back(i);
    return out;
  }
  if (count == 1) return {0};
  for (size_t i = 0; i < count; ++i) {
    // Rounded i*(total-1)/(count-1): strictly increasing as total > count.
    out.push_back((i * (total - 1) + (count - 1) / 2) / (count - 1));
  }
  return out;
}

StatusOr<ChoiceRequest> BuildDistillationRequest(const DistillationInput& input,
                                                 const PromptLimits& limits) {
  ChoiceRequest req;
  req.schema_name = std::string(format::kDistillSchemaName);
  req.system_prompt = std::string(format::kDistillSystem);
  req.num_candidates = static_cast<int>(input.candidates.size());
  req.allow_none = false;

  std::string text = std::string(format::kDistillMagic) + "\n";
  text +=
      std::string(format::kInstruction) + FoldLine(input.instruction) + "\n";
  const std::string hints = FoldLine(input.hints);
  text += std::string(format::kHints) + (hints.empty() ? "none" : hints) + "\n";
  IOM_RETURN_IF_ERROR(AppendCandidates(input.candidates, limits, &text));
  IOM_RETURN_IF_ERROR(AppendOperations(input.operations, limits, &text));
  AppendActions(input.actions, limits, &text);

  const std::vector<size_t> keyframes =
      SampleEvenly(input.frames.size(),
                   static_cast<size_t>(std::max(limits.max_keyframes, 0)));
  if (keyframes.empty()) {
    text += std::string(format::kKeyframes) + ": none\n";
  } else {
    text += std::string(format::kKeyframes) + " (" +
            std::to_string(keyframes.size()) + " of " +
            std::to_string(input.frames.size()) +
            " frames): follow as images, in time order.\n";
  }
  text += std::string(format::kDistillQuestion) + "\n";
  req.user_parts.push_back(ContentPart::Text(std::move(text)));
  IOM_RETURN_IF_ERROR(
      AppendKeyframes(input.frames, keyframes, limits, &req.user_parts));
  req.user_parts.push_back(
      ContentPart::Text(std::string(format::kDistillAnswer)));
  return req;
}

StatusOr<ChoiceRequest> BuildRecallRequest(const RecallInput& input,
                                           const PromptLimits& limits) {
  const size_t n = input.candidate_images.size();
  if (n == 0) return InvalidArgument("vlm prompt: no recall candidates");
  if (n > static_cast<size_t>(limits.max_recall_candidates)) {
    return InvalidArgument("vlm prompt: more than " +
                           std::to_string(limits.max_recall_candidates) +
                           " recall candidates");
  }
  ChoiceRequest req;
  req.schema_name = std::string(format::kRecallSchemaName);
  req.system_prompt = std::string(format::kRecallSystem);
  req.num_candidates = static_cast<int>(n);
  req.allow_none = true;

  std::string text = std::string(format::kRecallMagic) + "\n";
  text +=
      std::string(format::kInstruction) + FoldLine(input.instruction) + "\n";
  text += std::string(format::kCandidates) + std::to_string(n) +
          "): one stored key view per candidate instance follows the query "
          "view.\n";
  text += std::string(format::kRecallQuestion) + "\n";
  req.user_parts.push_back(ContentPart::Text(std::move(text)));

  IOM_ASSIGN_OR_RETURN(std::string query_mime,
                       CheckImage(input.query_image, limits, "query image"));
  req.user_parts.push_back(ContentPart::Text(std::string(format::kQueryView)));
  req.user_parts.push_back(
      ContentPart::Image(input.query_image, std::move(query_mime)));
  for (size_t i = 0; i < n; ++i) {
    IOM_ASSIGN_OR_RETURN(std::string mime,
                         CheckImage(input.candidate_images[i], limits,
                                    "candidate image " + std::to_string(i)));
    req.user_parts.push_back(ContentPart::Text(
        std::string(format::kCandidateView) + std::to_string(i) + "]:"));
    req.user_parts.push_back(
        ContentPart::Image(input.candidate_images[i], std::move(mime)));
  }
  req.user_parts.push_back(
      ContentPart::Text(std::string(format::kRecallAnswer)));
  return req;
}

}  // namespace iom::vlm
