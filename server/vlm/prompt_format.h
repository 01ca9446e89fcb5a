// The exact text format of IOM's VLM prompts, version 1.
//
// The mock VLM (tests/mock_vlm) parses these prompts to answer
// deterministically, and operators read them in docs/vlm.md, so the format
// is a contract: change it only together with the version line, the mock
// and the docs. Header-only constants, no dependencies.
//
// Both prompts are one system message and one user message. The user
// message's FIRST part is a text part whose lines are, in order:
//
// Distillation (schema "iom_distillation", answer: candidate index):
//
//   IOM-DISTILL/1
//   Instruction: <vague task instruction, one line>
//   Hints: <hints folded onto one line, or "none">
//   Candidates (<m>):
//   [0] <op>, <op>, ...
//   [1] <op>, ...
//   Executed operations (<n> reported, <k> shown):
//   1. <op>
//   2. <op> -> failed            (" -> <outcome>" only when reported)
//   ... <j> operations omitted ...   (only when truncated)
//   Executed actions (<T> steps x <D> dims, <k> steps shown):
//   t=<step>: <v> <v> ...        (" ... (+<r> dims)" when dims truncated)
//   Keyframes (<k> of <F> frames): follow as images, in time order.
//   Question: <fixed text, one line>
//
//   An absent log reads "Executed operations: none reported",
//   "Executed actions: none reported", "Keyframes: none". Operation numbers
//   are 1-based positions in the robot's full log, so they skip across an
//   omitted run. Op names never contain ',' or whitespace.
//   Then, per keyframe j (1-based): a text part "Keyframe <j>: frame <i> of
//   <F>" (i 0-based) and an image part. Last: a text part with the answer
//   instruction (kDistillAnswer).
//
// Recall verification (schema "iom_recall", answer: index or "none"):
//
//   IOM-RECALL/1
//   Instruction: <vague task instruction, one line>
//   Candidates (<n>): one stored key view per candidate instance follows the
//   query view.
//   Question: <fixed text, one line>
//
//   Then a text part "Query view:" and the query image, then per candidate
//   i (0-based) a text part "Candidate [<i>]:" and its key-view image, then
//   a text part with the answer instruction (kRecallAnswer).
//
// Answer schema: {"choice": <int in enum>} for distillation; for recall
// "choice" is anyOf an integer enum and the string enum ["none"]. Object with
// additionalProperties false and "choice" required (OpenAI strict mode).
#ifndef IOM_SERVER_VLM_PROMPT_FORMAT_H_
#define IOM_SERVER_VLM_PROMPT_FORMAT_H_

#include <string_view>

namespace iom::vlm::format {

inline constexpr std::string_view kDistillMagic = "IOM-DISTILL/1";
inline constexpr std::string_view kRecallMagic = "IOM-RECALL/1";

inline constexpr std::string_view kDistillSchemaName = "iom_distillation";
inline constexpr std::string_view kRecallSchemaName = "iom_recall";
inline constexpr std::string_view kAnswerField = "choice";
inline constexpr std::string_view kNone = "none";

// Line prefixes, in the order they appear.
inline constexpr std::string_view kInstruction = "Instruction: ";
inline constexpr std::string_view kHints = "Hints: ";
inline constexpr std::string_view kCandidates = "Candidates (";
inline constexpr std::string_view kOperations = "Executed operations";
inline constexpr std::string_view kActions = "Executed actions";
inline constexpr std::string_view kKeyframes = "Keyframes";
inline constexpr std::string_view kQuestion = "Question: ";
inline constexpr std::string_view kNoneReported = ": none reported";
inline constexpr std::string_view kOutcomeArrow = " -> ";
inline constexpr std::string_view kOpSeparator = ", ";
inline constexpr std::string_view kQueryView = "Query view:";
inline constexpr std::string_view kCandidateView = "Candidate [";

inline constexpr std::string_view kDistillSystem =
    "You are the procedure-distillation module of a robot's instance memory. "
    "You read one encounter of a robot with one object instance and name the "
    "candidate procedure that the encounter shows to be right for that "
    "instance. You answer only with JSON matching the given schema.";

inline constexpr std::string_view kDistillQuestion =
    "Question: The robot tried to perform the instruction on this object "
    "instance. Its log may contain probes and retries; what they revealed "
    "about the object's hidden state (for example a latch, a lock, a turning "
    "direction or a number of turns) decides which candidate is the shortest "
    "procedure that completes the task on this instance with no droppable "
    "operation. A failed operation that later succeeds with nothing changed "
    "in between was execution noise, not evidence. Choose that candidate "
    "whether or not this encounter itself succeeded.";

inline constexpr std::string_view kDistillAnswer =
    "Answer with JSON {\"choice\": <candidate number>} naming exactly one "
    "candidate from the list.";

inline constexpr std::string_view kRecallSystem =
    "You are the recognition module of a robot's instance memory. You decide "
    "whether the object in the robot's current view is one particular "
    "object instance it has seen before. You answer only with JSON matching "
    "the given schema.";

inline constexpr std::string_view kRecallQuestion =
    "Question: Is the object in the query view the same physical instance as "
    "one of the candidates? Objects of the same kind can look alike: judge by "
    "instance-specific details (colour, markings, wear, attached items), not "
    "by category, and ignore changes of viewpoint, lighting and background. "
    "If no candidate is clearly the same instance, answer \"none\".";

inline constexpr std::string_view kRecallAnswer =
    "Answer with JSON {\"choice\": <candidate number>} for the matching "
    "candidate, or {\"choice\": \"none\"} if none matches.";

}  // namespace iom::vlm::format

#endif  // IOM_SERVER_VLM_PROMPT_FORMAT_H_
