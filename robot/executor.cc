#include "robot/executor.h"

#include <cctype>

#include "robot/command_executor.h"
#include "robot/http_executor.h"
#include "robot/scripted_executor.h"

namespace iom::robot {

bool IsSafeSkillToken(const std::string& value) {
  if (value.empty() || value.size() > 128) return false;
  for (size_t i = 0; i < value.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(value[i]);
    const bool alnum = std::isalnum(c) != 0;
    if (i == 0 ? !alnum : !(alnum || c == '_' || c == '.' || c == '-')) {
      return false;
    }
  }
  return true;
}

StatusOr<std::unique_ptr<SkillExecutor>> MakeExecutor(
    const std::string& spec, const ExecutorOptions& options) {
  if (options.op_timeout.count() <= 0) {
    return InvalidArgument("executor: the op timeout must be positive");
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
