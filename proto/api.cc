#include "proto/api.h"

#include <cmath>

#include "proto/base64.h"
#include "proto/json_util.h"

namespace iom {
namespace {

using json = nlohmann::json;

StatusOr<Sequence> ParseOpList(const json& value, const std::string& field,
                               const RequestLimits& limits) {
  if (!value.is_array()) return InvalidArgument(field + ": expected an array");
  if (value.size() > limits.max_operations) {
    return Status(StatusCode::kPayloadTooLarge,
                  field + ": more than " +
                      std::to_string(limits.max_operations) + " ops");
  }
  Sequence ops;
  for (size_t i = 0; i < value.size(); ++i) {
    const json& op = value[i];
    if (!op.is_string() || op.get_ref<const std::string&>().empty() ||
        op.get_ref<const std::string&>().size() > limits.max_string) {
      return InvalidArgument(field + "[" + std::to_string(i) +
                             "]: expected an op name");
    }
    ops.push_back(op.get<std::string>());
  }
  return ops;
}

StatusOr<std::vector<ExecutedOp>> ParseOperations(const json& value,
                                                  const RequestLimits& limits) {
  if (!value.is_array()) {
    return InvalidArgument("operations: expected an array");
  }
  if (value.size() > limits.max_operations) {
    return Status(
        StatusCode::kPayloadTooLarge,
        "operations: more than " + std::to_string(limits.max_operations));
  }
  std::vector<ExecutedOp> ops;
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string at = "operations[" + std::to_string(i) + "]";
    const json& entry = value[i];
    if (!entry.is_object()) return InvalidArgument(at + ": expected an object");
    IOM_RETURN_IF_ERROR(CheckFields(entry, {"op", "outcome"}, at));
    ExecutedOp step;
    IOM_ASSIGN_OR_RETURN(step.op,
                         RequiredString(entry, "op", limits.max_string));
    IOM_ASSIGN_OR_RETURN(std::optional<std::string> outcome,
                         OptionalString(entry, "outcome", 32));
    if (outcome) {
      std::optional<Outcome> parsed = ParseOutcome(*outcome);
      if (!parsed) {
        return InvalidArgument(at +
                               ".outcome: expected succeeded, failed "
                               "or unknown");
      }
      step.outcome = *parsed;
    }
    ops.push_back(std::move(step));
  }
  return ops;
}

StatusOr<std::vector<std::vector<double>>> ParseActions(
    const json& value, const RequestLimits& limits) {
  if (!value.is_array()) return InvalidArgument("actions: expected an array");
  if (value.size() > limits.max_actions) {
    return Status(StatusCode::kPayloadTooLarge, "actions: too many steps");
  }
  std::vector<std::vector<double>> actions;
  actions.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) {
    const json& step = value[i];
    const std::string at = "actions[" + std::to_string(i) + "]";
    if (!step.is_array() || step.size() > limits.max_action_dims) {
      return InvalidArgument(at + ": expected an array of at most " +
                             std::to_string(limits.max_action_dims) +
                             " numbers");
    }
    std::vector<double> row;
    for (const json& x : step) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) {
        return InvalidArgument(at + ": expected finite numbers");
      }
      row.push_back(x.get<double>());
    }
    actions.push_back(std::move(row));
  }
  return actions;
}

Status ExpectObject(const json& body) {
  if (!body.is_object()) return InvalidArgument("body: expected a JSON object");
  return Status::Ok();
}

}  // namespace

StatusOr<std::string> ParseImageField(const json& value,
                                      const std::string& field,
                                      const RequestLimits& limits) {
  const json* text = &value;
  if (value.is_object()) {
    IOM_RETURN_IF_ERROR(CheckFields(value, {"data", "content_type"}, field));
    auto it = value.find("data");
    if (it == value.end()) return InvalidArgument(field + ".data: required");
    text = &*it;
  }
  if (!text->is_string()) {
    return InvalidArgument(field +
                           ": expected {\"data\": \"<base64>\"} or a "
                           "base64 string");
  }
  const std::string& encoded = text->get_ref<const std::string&>();
  if (encoded.size() / 4 * 3 > limits.max_image_bytes + 3) {
    return Status(StatusCode::kPayloadTooLarge,
                  field + ": image larger than " +
                      std::to_string(limits.max_image_bytes) + " bytes");
  }
  StatusOr<std::string> bytes = Base64Decode(encoded);
  if (!bytes.ok()) return bytes.status().WithContext(field);
  if (bytes->empty()) return InvalidArgument(field + ": empty image");
  return bytes;
}

StatusOr<RecallRequest> ParseRecallRequest(const json& body,
                                           const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(
      CheckFields(body, {"task", "image", "robot_id", "object_key"}, "body"));
  RecallRequest req;
  IOM_ASSIGN_OR_RETURN(req.task,
                       RequiredString(body, "task", limits.max_string));
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> robot,
                       OptionalString(body, "robot_id", limits.max_string));
  req.robot_id = robot.value_or("");
  IOM_ASSIGN_OR_RETURN(req.object_key,
                       OptionalString(body, "object_key", limits.max_string));
  if (req.object_key && req.object_key->empty()) req.object_key.reset();
  auto image = body.find("image");
  if (image == body.end() || image->is_null()) {
    if (!req.object_key) {
      return InvalidArgument("image: required (or give object_key)");
    }
    return req;
  }
  IOM_ASSIGN_OR_RETURN(req.image, ParseImageField(*image, "image", limits));
  return req;
}

StatusOr<EncounterRequest> ParseEncounterRequest(const json& body,
                                                 const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(
      CheckFields(body,
                  {"task", "robot_id", "recall_id", "instance_id", "object_key",
                   "idempotency_key", "first_frame", "frames", "operations",
                   "actions", "success", "conditioned_on"},
                  "body"));
  EncounterRequest req;
  IOM_ASSIGN_OR_RETURN(req.task,
                       RequiredString(body, "task", limits.max_string));
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> robot,
                       OptionalString(body, "robot_id", limits.max_string));
  req.robot_id = robot.value_or("");
  IOM_ASSIGN_OR_RETURN(req.recall_id, OptionalId(body, "recall_id"));
  IOM_ASSIGN_OR_RETURN(req.instance_id, OptionalId(body, "instance_id"));
  IOM_ASSIGN_OR_RETURN(req.object_key,
                       OptionalString(body, "object_key", limits.max_string));
  IOM_ASSIGN_OR_RETURN(
      req.idempotency_key,
      OptionalString(body, "idempotency_key", limits.max_string));
  auto success = body.find("success");
  if (success == body.end() || !success->is_boolean()) {
    return InvalidArgument("success: required boolean");
  }
  req.success = success->get<bool>();
  if (auto it = body.find("first_frame"); it != body.end() && !it->is_null()) {
    IOM_ASSIGN_OR_RETURN(req.first_frame,
                         ParseImageField(*it, "first_frame", limits));
  } else if (!req.recall_id && !req.instance_id && !req.object_key) {
    return InvalidArgument(
        "first_frame: required unless recall_id, instance_id or object_key "
        "identifies the instance");
  }
  if (auto it = body.find("frames"); it != body.end() && !it->is_null()) {
    if (!it->is_array()) return InvalidArgument("frames: expected an array");
    if (it->size() > limits.max_frames) {
      return Status(StatusCode::kPayloadTooLarge,
                    "frames: more than " + std::to_string(limits.max_frames));
    }
    for (size_t i = 0; i < it->size(); ++i) {
      IOM_ASSIGN_OR_RETURN(
          std::string frame,
          ParseImageField((*it)[i], "frames[" + std::to_string(i) + "]",
                          limits));
      req.frames.push_back(std::move(frame));
    }
  }
  if (auto it = body.find("operations"); it != body.end() && !it->is_null()) {
    IOM_ASSIGN_OR_RETURN(req.operations, ParseOperations(*it, limits));
  }
  if (auto it = body.find("actions"); it != body.end() && !it->is_null()) {
    IOM_ASSIGN_OR_RETURN(req.actions, ParseActions(*it, limits));
  }
  if (auto it = body.find("conditioned_on");
      it != body.end() && !it->is_null()) {
    IOM_ASSIGN_OR_RETURN(req.conditioned_on,
                         ParseOpList(*it, "conditioned_on", limits));
  }
  return req;
}

StatusOr<Sequence> ParseProcedureOverride(const json& body,
                                          const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(CheckFields(body, {"procedure", "reason"}, "body"));
  auto it = body.find("procedure");
  if (it == body.end()) return InvalidArgument("procedure: required");
  IOM_ASSIGN_OR_RETURN(Sequence procedure,
                       ParseOpList(*it, "procedure", limits));
  if (procedure.empty()) return InvalidArgument("procedure: empty");
  return procedure;
}

json EncounterBodyJson(const EncounterRequest& r) {
  json ops = json::array();
  for (const ExecutedOp& op : r.operations) {
    ops.push_back({{"op", op.op}, {"outcome", OutcomeName(op.outcome)}});
  }
  json out = {{"task", r.task},
              {"robot_id", r.robot_id},
              {"operations", ops},
              {"success", r.success},
              {"frame_count", r.frames.size()}};
  if (!r.actions.empty()) out["actions"] = r.actions;
  if (r.conditioned_on) out["conditioned_on"] = *r.conditioned_on;
  if (r.recall_id) out["recall_id"] = *r.recall_id;
  if (r.instance_id) out["instance_id"] = *r.instance_id;
  if (r.object_key) out["object_key"] = *r.object_key;
  return out;
}

}  // namespace iom
