#include "server/mcp/tools.h"

#include <algorithm>

#include "proto/json_util.h"
#include "server/replies/reply_json.h"
#include "server/replies/view_json.h"

namespace iom::mcp {
namespace {

using json = nlohmann::json;

// Text content mirrors the structured content: clients of protocol
// 2025-03-26, which predates structuredContent, read the text (and the
// specification asks servers to send both).
json TextContent(const json& value) {
  return json::array(
      {{{"type", "text"},
        {"text", value.dump(-1, ' ', false, json::error_handler_t::replace)}}});
}

json ErrorResult(const Status& status, std::string_view request_id) {
  const json body = {{"error",
                      {{"code", std::string(StatusCodeName(status.code()))},
                       {"message", status.message()},
                       {"request_id", std::string(request_id)}}}};
  return {{"content", TextContent(body)}, {"isError", true}};
}

}  // namespace

ToolSet::ToolSet(memory::MemoryService* memory, RequestLimits limits)
    : memory_(memory),
      limits_(limits),
      tools_({{"recall", Access::kWrite, &ToolSet::Recall},
              {"post_encounter", Access::kWrite, &ToolSet::PostEncounter},
              {"get_instance", Access::kRead, &ToolSet::GetInstance},
              {"list_instances", Access::kRead, &ToolSet::ListInstances},
              {"list_tasks", Access::kRead, &ToolSet::ListTasks}}),
      definitions_(ToolDefinitions()) {}

bool ToolSet::Has(std::string_view name) const {
  return std::any_of(tools_.begin(), tools_.end(),
                     [&](const Tool& t) { return t.name == name; });
}

json ToolSet::Call(std::string_view name, const json& arguments, Access access,
                   std::string_view request_id) const {
  const auto tool = std::find_if(tools_.begin(), tools_.end(),
                                 [&](const Tool& t) { return t.name == name; });
  if (tool == tools_.end()) {
    return ErrorResult(NotFound("no tool '" + std::string(name) + "'"),
                       request_id);
  }
  if (static_cast<int>(access) < static_cast<int>(tool->needs)) {
    return ErrorResult(
        Status(StatusCode::kPermissionDenied,
               "tool '" + tool->name + "' needs a token with scope write"),
        request_id);
  }
  if (!arguments.is_object()) {
    return ErrorResult(InvalidArgument("arguments: expected an object"),
                       request_id);
  }
  StatusOr<json> answer = (this->*(tool->run))(arguments);
  if (!answer.ok()) return ErrorResult(answer.status(), request_id);
  return {{"content", TextContent(*answer)},
          {"structuredContent", std::move(answer).value()}};
}

StatusOr<json> ToolSet::Recall(const json& args) const {
  IOM_ASSIGN_OR_RETURN(RecallRequest request,
                       ParseRecallRequest(args, limits_));
  IOM_ASSIGN_OR_RETURN(memory::RecallReply reply, memory_->Recall(request));
  return replies::RecallReplyJson(reply);
}

StatusOr<json> ToolSet::PostEncounter(const json& args) const {
  IOM_ASSIGN_OR_RETURN(EncounterRequest request,
                       ParseEncounterRequest(args, limits_));
  IOM_ASSIGN_OR_RETURN(memory::EncounterReply reply,
                       memory_->PostEncounter(request));
  // REST tells a replay by its 200; a tool result has no status, so the
  // body says it (a replay's body already does).
  json body = replies::EncounterReplyJson(reply);
  body["replayed"] = reply.replayed;
  return body;
}

StatusOr<json> ToolSet::GetInstance(const json& args) const {
  IOM_RETURN_IF_ERROR(CheckFields(args, {"instance_id"}, "arguments"));
  IOM_ASSIGN_OR_RETURN(std::optional<int64_t> id,
                       OptionalId(args, "instance_id"));
  if (!id) return InvalidArgument("instance_id: required");
  IOM_ASSIGN_OR_RETURN(memory::InstanceView view, memory_->GetInstance(*id));
  return replies::InstanceViewJson(view);
}

StatusOr<json> ToolSet::ListInstances(const json& args) const {
  IOM_RETURN_IF_ERROR(
      CheckFields(args, {"task", "limit", "cursor"}, "arguments"));
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> task,
                       OptionalString(args, "task", limits_.max_string));
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> cursor,
                       OptionalString(args, "cursor", limits_.max_string));
  int limit = 100;
  if (const auto it = args.find("limit"); it != args.end() && !it->is_null()) {
    if (!it->is_number_integer() || *it < 1 || *it > 1000) {
      return InvalidArgument("limit: expected an integer 1..1000");
    }
    limit = it->get<int>();
  }
  IOM_ASSIGN_OR_RETURN(memory::InstanceList page,
                       memory_->ListInstances(task, limit, cursor));
  return replies::InstanceListJson(page);
}

StatusOr<json> ToolSet::ListTasks(const json& args) const {
  IOM_RETURN_IF_ERROR(CheckFields(args, {}, "arguments"));
  return replies::TaskListJson(memory_->ListTasks());
}

}  // namespace iom::mcp
