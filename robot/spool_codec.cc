// The spool's file format: the encounter request as JSON, images base64.
//   {"format": "iom-robot-spool/1", "request": {task, robot_id, ...}}
#include <nlohmann/json.hpp>

#include "proto/base64.h"
#include "robot/spool.h"

namespace iom::robot {
namespace {

constexpr char kFormat[] = "iom-robot-spool/1";

Outcome OutcomeOf(const std::string& name) {
  return ParseOutcome(name).value_or(Outcome::kUnknown);
}

template <typename T>
void PutOptional(nlohmann::json& out, const char* field,
                 const std::optional<T>& value) {
  if (value) out[field] = *value;
}

StatusOr<std::string> Image(const nlohmann::json& value) {
  if (!value.is_string()) return InvalidArgument("spool: image: not a string");
  return Base64Decode(value.get<std::string>());
}

Status DecodeImages(const nlohmann::json& r, client::EncounterRequest& out) {
  if (r.contains("first_frame")) {
    IOM_ASSIGN_OR_RETURN(out.first_frame, Image(r["first_frame"]));
  }
  for (const nlohmann::json& f : r.value("frames", nlohmann::json::array())) {
    IOM_ASSIGN_OR_RETURN(std::string frame, Image(f));
    out.frames.push_back(std::move(frame));
  }
  return Status::Ok();
}

}  // namespace

std::string Spool::Encode(const client::EncounterRequest& request) {
  nlohmann::json r;
  r["task"] = request.task;
  r["robot_id"] = request.robot_id;
  PutOptional(r, "recall_id", request.recall_id);
  PutOptional(r, "instance_id", request.instance_id);
  PutOptional(r, "object_key", request.object_key);
  PutOptional(r, "idempotency_key", request.idempotency_key);
  r["first_frame"] = Base64Encode(request.first_frame);
  r["frames"] = nlohmann::json::array();
  for (const std::string& frame : request.frames) {
    r["frames"].push_back(Base64Encode(frame));
  }
  r["operations"] = nlohmann::json::array();
  for (const ExecutedOp& op : request.operations) {
    r["operations"].push_back(
        {{"op", op.op}, {"outcome", OutcomeName(op.outcome)}});
  }
  r["actions"] = request.actions;
  r["success"] = request.success;
  PutOptional(r, "conditioned_on", request.conditioned_on);
  return nlohmann::json{{"format", kFormat}, {"request", r}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

StatusOr<client::EncounterRequest> Spool::Decode(const std::string& text) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (!doc.is_object() || doc.value("format", "") != kFormat ||
      !doc.contains("request") || !doc["request"].is_object()) {
    return InvalidArgument("spool: not an " + std::string(kFormat) + " file");
  }
  const nlohmann::json& r = doc["request"];
  client::EncounterRequest out;
  try {
    out.task = r.at("task").get<std::string>();
    out.robot_id = r.value("robot_id", "");
    if (r.contains("recall_id")) out.recall_id = r["recall_id"].get<int64_t>();
    if (r.contains("instance_id")) {
      out.instance_id = r["instance_id"].get<int64_t>();
    }
    if (r.contains("object_key")) {
      out.object_key = r["object_key"].get<std::string>();
    }
    if (r.contains("idempotency_key")) {
      out.idempotency_key = r["idempotency_key"].get<std::string>();
    }
    for (const nlohmann::json& op : r.at("operations")) {
      out.operations.push_back(
          {op.at("op").get<std::string>(),
           OutcomeOf(op.at("outcome").get<std::string>())});
    }
    out.actions = r.value("actions", std::vector<std::vector<double>>{});
    out.success = r.at("success").get<bool>();
    if (r.contains("conditioned_on")) {
      out.conditioned_on = r["conditioned_on"].get<std::vector<std::string>>();
    }
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgument(std::string("spool: malformed request: ") +
                           e.what());
  }
  IOM_RETURN_IF_ERROR(DecodeImages(r, out));
  return out;
}

}  // namespace iom::robot
