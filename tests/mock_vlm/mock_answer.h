// The mock VLM's "reasoning": reads an IOM prompt (server/vlm/
// prompt_format.h) out of a chat-completions request and answers it
// deterministically, shaped as the request's response_format asks.
//
//   Distillation: the candidate equal to the longest suffix of the executed
//   op sequence (the procedure the robot finished with), else candidate 0.
//   Recall: the candidate whose key view's thumbnail is closest to the
//   query's, if within the match threshold, else "none".
//
// Thread-safety: pure functions.
#ifndef IOM_TESTS_MOCK_VLM_MOCK_ANSWER_H_
#define IOM_TESTS_MOCK_VLM_MOCK_ANSWER_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace iom::mock {

enum class PromptKind { kDistill, kRecall };

struct MockAnswer {
  std::string error;  // non-empty: the request is not an IOM prompt (400)
  PromptKind kind = PromptKind::kDistill;
  int num_candidates = 0;
  std::optional<int> index;  // nullopt: none
  int best = 0;              // recall: the closest candidate, even if too far
};

// Decides the answer to a chat-completions request body.
MockAnswer Decide(const nlohmann::json& request, double match_threshold);

// The distillation rule on its own: longest candidate that is a suffix of
// `ops`, else 0.
int LongestSuffixCandidate(const std::vector<std::vector<std::string>>& cands,
                           const std::vector<std::string>& ops);

// A deliberately wrong but valid answer (the paper's ~12% door case).
std::optional<int> WrongAnswer(const MockAnswer& answer);

// The assistant message content for `index`, shaped by the request's
// response_format: the schema's answer property, integer or string enum
// values, and "none" only where the schema admits it.
std::string ShapeContent(const nlohmann::json& request,
                         const MockAnswer& answer, std::optional<int> index,
                         bool fence);

}  // namespace iom::mock

#endif  // IOM_TESTS_MOCK_VLM_MOCK_ANSWER_H_
