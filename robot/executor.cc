#include "robot/executor.h"

#include <algorithm>
#include <cctype>

#include "robot/command_executor.h"
#include "robot/http_executor.h"
#include "robot/scripted_executor.h"

namespace iom::robot {

// Op and task names of the catalog are a few dozen characters; 128 leaves
// room and keeps a command line or URL built from them short.
constexpr size_t kMaxSkillTokenLength = 128;

bool IsSafeSkillToken(const std::string& value) {
  if (value.empty() || value.size() > kMaxSkillTokenLength) return false;
  for (size_t i = 0; i < value.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(value[i]);
    const bool alnum = std::isalnum(c) != 0;
    if (i == 0 ? !alnum : !(alnum || c == '_' || c == '.' || c == '-')) {
      return false;
    }
  }
  return true;
}

Status AddOpTimeout(const std::string& spec, ExecutorOptions& options) {
  const size_t eq = spec.find('=');
  const std::string op = spec.substr(0, eq);
  if (eq == std::string::npos || !IsSafeSkillToken(op)) {
    return InvalidArgument("executor: expected OP=MS as an op timeout, got '" +
                           spec + "'");
  }
  const std::string ms = spec.substr(eq + 1);
  if (ms.empty() || ms.size() > 9 ||
      !std::all_of(ms.begin(), ms.end(),
                   [](unsigned char c) { return std::isdigit(c) != 0; }) ||
      std::stol(ms) <= 0) {
    return InvalidArgument("executor: the timeout of " + op +
                           " must be a positive number of ms, got '" + ms +
                           "'");
  }
  options.op_timeouts[op] = std::chrono::milliseconds(std::stol(ms));
  return Status::Ok();
}

StatusOr<std::unique_ptr<SkillExecutor>> MakeExecutor(
    const std::string& spec, const ExecutorOptions& options) {
  if (options.op_timeout.count() <= 0) {
    return InvalidArgument("executor: the op timeout must be positive");
  }
  for (const auto& [op, timeout] : options.op_timeouts) {
    if (timeout.count() <= 0) {
      return InvalidArgument("executor: the timeout of " + op +
                             " must be positive");
    }
  }
  const size_t colon = spec.find(':');
  const std::string scheme = spec.substr(0, colon);
  const std::string rest =
      colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (scheme == "exec") {
    IOM_ASSIGN_OR_RETURN(auto executor, CommandExecutor::Create(rest, options));
    return std::unique_ptr<SkillExecutor>(std::move(executor));
  }
  if (scheme == "http" || scheme == "https") {
    // "http:http://host/skill", or the URL itself.
    const std::string url = rest.rfind("//", 0) == 0 ? spec : rest;
    IOM_ASSIGN_OR_RETURN(auto executor,
                         HttpSkillExecutor::Create(url, options));
    return std::unique_ptr<SkillExecutor>(std::move(executor));
  }
  if (scheme == "script") {
    if (rest.empty())
      return InvalidArgument("executor: script:FILE needs a file");
    IOM_ASSIGN_OR_RETURN(auto executor, ScriptedExecutor::FromFile(rest));
    return std::unique_ptr<SkillExecutor>(std::move(executor));
  }
  return InvalidArgument(
      "executor: expected exec:CMD, http:URL or script:FILE,"
      " got '" +
      spec + "'");
}

}  // namespace iom::robot
