#include "policy/encoding.h"

#include <algorithm>

namespace iom::policy {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return s;
}

}  // namespace

std::string CanonicalText(const Procedure& procedure) {
  std::string out = "[";
  for (size_t i = 0; i < procedure.size(); ++i) {
    if (i > 0) out += ", ";
    out += procedure[i];
  }
  return out + "]";
}

StatusOr<Procedure> ParseCanonicalText(std::string_view text) {
  text = Trim(text);
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') {
    return InvalidArgument("procedure text: expected [op, op, ...]");
  }
  text = Trim(text.substr(1, text.size() - 2));
  Procedure out;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    const std::string_view op = Trim(text.substr(0, comma));
    if (op.empty()) return InvalidArgument("procedure text: empty op name");
    out.emplace_back(op);
    if (comma == std::string_view::npos) break;
    text = text.substr(comma + 1);
    if (Trim(text).empty()) {
      return InvalidArgument("procedure text: trailing comma");
    }
  }
  return out;
}

std::vector<float> OneHot(const Task& task, const Procedure& procedure) {
  const auto& candidates = task.procedures();
  std::vector<float> out(candidates.size() + 1, 0.0f);
  const auto it = std::find(candidates.begin(), candidates.end(), procedure);
  out[static_cast<size_t>(it - candidates.begin())] = 1.0f;
  return out;
}

}  // namespace iom::policy
