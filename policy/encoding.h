// Procedure encodings a learned policy can consume (the paper feeds K to its
// policy through a text encoder; one-hot over 𝒦 suits small policies).
#ifndef IOM_POLICY_ENCODING_H_
#define IOM_POLICY_ENCODING_H_

#include <string>
#include <vector>

#include "proto/status.h"
#include "proto/task.h"

namespace iom::policy {

// "[release-latch, open-door]", the paper's notation.
std::string CanonicalText(const Procedure& procedure);
StatusOr<Procedure> ParseCanonicalText(std::string_view text);

// |𝒦| + 1 entries: 1 at K's index in task.procedures(), or at the last slot
// when K is not a candidate (a probe or an arbitrary sequence).
std::vector<float> OneHot(const Task& task, const Procedure& procedure);

}  // namespace iom::policy

#endif  // IOM_POLICY_ENCODING_H_
