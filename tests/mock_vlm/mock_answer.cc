#include "tests/mock_vlm/mock_answer.h"

#include <charconv>
#include <limits>
#include <sstream>
#include <string_view>

#include "proto/base64.h"
#include "server/vlm/prompt_format.h"
#include "tests/mock_vlm/image_similarity.h"

namespace iom::mock {
namespace {

using nlohmann::json;
namespace format = vlm::format;

struct Part {
  bool is_image = false;
  std::string text;  // text, or the image's data URL
};

std::vector<Part> UserParts(const json& request) {
  std::vector<Part> parts;
  const auto messages = request.find("messages");
  if (messages == request.end() || !messages->is_array()) return parts;
  for (const json& m : *messages) {
    if (!m.is_object() || m.value("role", "") != "user") continue;
    parts.clear();  // the last user message is the question
    const auto content = m.find("content");
    if (content == m.end()) continue;
    if (content->is_string())
      parts.push_back({false, content->get<std::string>()});
    if (!content->is_array()) continue;
    for (const json& p : *content) {
      if (!p.is_object()) continue;
      const std::string type = p.value("type", "");
      if (type == "text" && p.contains("text") && p["text"].is_string()) {
        parts.push_back({false, p["text"].get<std::string>()});
      } else if (type == "image_url" && p.contains("image_url")) {
        const json& iu = p["image_url"];
        std::string url = iu.is_string()   ? iu.get<std::string>()
                          : iu.is_object() ? iu.value("url", "")
                                           : "";
        parts.push_back({true, std::move(url)});
      }
    }
  }
  return parts;
}

std::optional<std::string> DecodeDataUrl(std::string_view url) {
  const size_t comma = url.find(";base64,");
  if (url.rfind("data:", 0) != 0 || comma == std::string_view::npos) {
    return std::nullopt;
  }
  StatusOr<std::string> bytes = Base64Decode(url.substr(comma + 8));
  if (!bytes.ok()) return std::nullopt;
  return std::move(bytes).value();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitOps(std::string_view s) {
  std::vector<std::string> ops;
  while (true) {
    const size_t sep = s.find(format::kOpSeparator);
    ops.emplace_back(s.substr(0, sep));
    if (sep == std::string_view::npos) return ops;
    s.remove_prefix(sep + format::kOpSeparator.size());
  }
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// "Candidates (12)..." -> 12.
int CountAfterCandidates(std::string_view line) {
  line.remove_prefix(format::kCandidates.size());
  int n = -1;
  std::from_chars(line.data(), line.data() + line.size(), n);
  return n;
}

// Parses the candidate list and the op log of a distillation prompt.
std::string ParseDistill(const std::vector<std::string>& lines,
                         std::vector<std::vector<std::string>>* candidates,
                         std::vector<std::string>* ops) {
  for (size_t i = 0; i < lines.size(); ++i) {
    if (StartsWith(lines[i], format::kCandidates)) {
      for (size_t j = i + 1; j < lines.size() && StartsWith(lines[j], "[");
           ++j) {
        const std::string expected =
            "[" + std::to_string(candidates->size()) + "] ";
        if (!StartsWith(lines[j], expected)) return "candidate out of order";
        candidates->push_back(
            SplitOps(std::string_view(lines[j]).substr(expected.size())));
      }
      if (static_cast<int>(candidates->size()) !=
          CountAfterCandidates(lines[i])) {
        return "candidate count mismatch";
      }
    } else if (StartsWith(lines[i], format::kOperations)) {
      for (size_t j = i + 1; j < lines.size(); ++j) {
        const std::string& l = lines[j];
        if (StartsWith(l, "... ")) continue;
        const size_t dot = l.find(". ");
        if (l.empty() || l[0] < '0' || l[0] > '9' || dot == std::string::npos)
          break;
        std::string_view op = std::string_view(l).substr(dot + 2);
        op = op.substr(0, op.find(format::kOutcomeArrow));
        ops->emplace_back(op);
      }
    }
  }
  return candidates->empty() ? "no candidates" : "";
}

MockAnswer DecideDistill(const std::vector<std::string>& lines) {
  MockAnswer a;
  a.kind = PromptKind::kDistill;
  std::vector<std::vector<std::string>> candidates;
  std::vector<std::string> ops;
  a.error = ParseDistill(lines, &candidates, &ops);
  a.num_candidates = static_cast<int>(candidates.size());
  a.index = LongestSuffixCandidate(candidates, ops);
  a.best = *a.index;
  return a;
}

MockAnswer DecideRecall(const std::vector<std::string>& lines,
                        const std::vector<Part>& parts, double threshold) {
  MockAnswer a;
  a.kind = PromptKind::kRecall;
  for (const std::string& l : lines) {
    if (StartsWith(l, format::kCandidates))
      a.num_candidates = CountAfterCandidates(l);
  }
  if (a.num_candidates <= 0) {
    a.error = "no candidate count";
    return a;
  }
  std::optional<std::vector<unsigned char>> query;
  std::vector<std::optional<std::vector<unsigned char>>> cands(
      a.num_candidates);
  std::string label;
  for (const Part& p : parts) {
    if (!p.is_image) {
      label = p.text;
      continue;
    }
    const auto bytes = DecodeDataUrl(p.text);
    const auto image = bytes ? DecodeImage(*bytes) : std::nullopt;
    std::optional<std::vector<unsigned char>> thumb;
    if (image) thumb = Thumbnail(*image);
    if (!thumb) {
      a.error = "undecodable image after '" + label + "'";
      return a;
    }
    if (label == format::kQueryView) {
      query = std::move(thumb);
    } else if (StartsWith(label, format::kCandidateView)) {
      int i = -1;
      std::from_chars(label.data() + format::kCandidateView.size(),
                      label.data() + label.size(), i);
      if (i < 0 || i >= a.num_candidates) {
        a.error = "bad candidate label '" + label + "'";
        return a;
      }
      cands[i] = std::move(thumb);
    }
  }
  if (!query) {
    a.error = "no query view";
    return a;
  }
  double best_distance = std::numeric_limits<double>::max();
  for (int i = 0; i < a.num_candidates; ++i) {
    if (!cands[i]) {
      a.error = "candidate " + std::to_string(i) + " has no image";
      return a;
    }
    const double d = ThumbnailDistance(*query, *cands[i]);
    if (d < best_distance) {
      best_distance = d;
      a.best = i;
    }
  }
  if (best_distance <= threshold) a.index = a.best;
  return a;
}

// Whether `value` satisfies the (small subset of JSON Schema) `schema`.
bool Admits(const json& schema, const json& value) {
  if (!schema.is_object()) return true;
  if (schema.contains("enum")) {
    for (const json& e : schema["enum"]) {
      if (e == value) return true;
    }
    return false;
  }
  if (schema.contains("anyOf")) {
    for (const json& sub : schema["anyOf"]) {
      if (Admits(sub, value)) return true;
    }
    return false;
  }
  const std::string type = schema.value("type", "");
  if (type == "integer") return value.is_number_integer();
  if (type == "string") return value.is_string();
  return true;
}

MockAnswer DecideParts(const std::vector<Part>& parts, double match_threshold) {
  if (parts.empty() || parts[0].is_image) {
    MockAnswer a;
    a.error = "no text prompt";
    return a;
  }
  const std::vector<std::string> lines = Lines(parts[0].text);
  if (!lines.empty() && lines[0] == format::kDistillMagic)
    return DecideDistill(lines);
  if (!lines.empty() && lines[0] == format::kRecallMagic) {
    return DecideRecall(lines, parts, match_threshold);
  }
  MockAnswer a;
  a.error =
      "not an IOM prompt (first line must be IOM-DISTILL/1 or IOM-RECALL/1)";
  return a;
}

}  // namespace

int LongestSuffixCandidate(const std::vector<std::vector<std::string>>& cands,
                           const std::vector<std::string>& ops) {
  int best = 0;
  size_t best_len = 0;
  for (size_t i = 0; i < cands.size(); ++i) {
    const auto& c = cands[i];
    if (c.empty() || c.size() > ops.size() || c.size() <= best_len) continue;
    if (std::equal(c.begin(), c.end(),
                   ops.end() - static_cast<long>(c.size()))) {
      best = static_cast<int>(i);
      best_len = c.size();
    }
  }
  return best;
}

MockAnswer Decide(const json& request, double match_threshold) {
  try {
    return DecideParts(UserParts(request), match_threshold);
  } catch (const json::exception& e) {
    // A field of an unexpected type (value() throws): the request's fault.
    MockAnswer a;
    a.error = std::string("malformed request: ") + e.what();
    return a;
  }
}

std::optional<int> WrongAnswer(const MockAnswer& answer) {
  const int n = answer.num_candidates;
  if (!answer.index.has_value()) return 0;
  if (n > 1) return (*answer.index + 1) % n;
  if (answer.kind == PromptKind::kRecall) return std::nullopt;
  return answer.index;  // a single candidate cannot be wrong
}

std::string ShapeContent(const json& request, const MockAnswer& answer,
                         std::optional<int> index, bool fence) {
  std::string field(format::kAnswerField);
  json property;  // null: unconstrained
  const json rf = request.value("response_format", json::object());
  if (rf.is_object() && rf.value("type", "") == "json_schema") {
    const json schema =
        rf.value("json_schema", json::object()).value("schema", json::object());
    const json props = schema.value("properties", json::object());
    const json required = schema.value("required", json::array());
    if (required.is_array() && !required.empty() && required[0].is_string()) {
      field = required[0].get<std::string>();
    } else if (props.is_object() && !props.empty()) {
      field = props.begin().key();
    }
    if (props.is_object() && props.contains(field)) property = props[field];
  }
  json value;
  if (!index.has_value() && Admits(property, std::string(format::kNone))) {
    value = std::string(format::kNone);
  } else {
    const int i = index.value_or(answer.best);
    value = Admits(property, i) || !Admits(property, std::to_string(i))
                ? json(i)
                : json(std::to_string(i));
  }
  const std::string content = json{{field, value}}.dump();
  return fence ? "```json\n" + content + "\n```" : content;
}

}  // namespace iom::mock
