#include "proto/api.h"

#include <cmath>

#include "proto/encounter_codec.h"
#include "proto/json_util.h"

namespace iom {
namespace {

using json = nlohmann::json;

StatusOr<Procedure> ParseOpList(const json& value, const std::string& field,
                                const RequestLimits& limits) {
  if (!value.is_array()) return InvalidArgument(field + ": expected an array");
  if (value.size() > limits.max_operations) {
    return Status(StatusCode::kPayloadTooLarge,
                  field + ": more than " +
                      std::to_string(limits.max_operations) + " ops");
  }
  Procedure ops;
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

StatusOr<std::optional<QrMode>> ParseQrField(const json& body) {
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> name,
                       OptionalString(body, "qr", 16));
  if (!name) return std::optional<QrMode>();
  std::optional<QrMode> mode = ParseQrMode(*name);
  if (!mode) return InvalidArgument("qr: expected never, auto or always");
  return mode;
}

// An image with its region, which may also be given at the top level
// ("region" next to "image"), but not both ways.
StatusOr<RegionImage> ParseMainImage(const json& body, const char* name,
                                     const RequestLimits& limits) {
  RegionImage out;
  auto top = body.find("region");
  const bool has_top = top != body.end() && !top->is_null();
  auto it = body.find(name);
  if (it == body.end() || it->is_null()) {
    if (has_top) {
      return InvalidArgument(std::string("region: no ") + name +
                             " to apply it to");
    }
    return out;
  }
  IOM_ASSIGN_OR_RETURN(out, ParseRegionImage(*it, name, limits));
  if (has_top) {
    if (out.region) {
      return InvalidArgument(std::string("region: given both here and in ") +
                             name + ".region");
    }
    IOM_ASSIGN_OR_RETURN(out.region, ParseRegion(*top, "region", limits));
  }
  return out;
}

Status TooManyRecallFrames(const RequestLimits& limits, size_t total) {
  return Status(StatusCode::kPayloadTooLarge,
                "images: a recall carries at most " +
                    std::to_string(limits.max_recall_frames) +
                    " frames (image and images together), got " +
                    std::to_string(total));
}

// Without `image`, images[0] takes its place.
void UseFirstFrameAsImage(RegionImage main, RecallRequest& req) {
  if (main.bytes.empty() && !req.images.empty()) {
    main = std::move(req.images.front());
    req.images.erase(req.images.begin());
  }
  req.image = std::move(main.bytes);
  req.region = std::move(main.region);
}

// A form's file part, checked as a decoded base64 image is.
StatusOr<std::string> CheckRawImage(const std::string& bytes,
                                    const std::string& field,
                                    const RequestLimits& limits) {
  if (bytes.size() > limits.max_image_bytes) {
    return Status(StatusCode::kPayloadTooLarge,
                  field + ": image larger than " +
                      std::to_string(limits.max_image_bytes) + " bytes");
  }
  if (bytes.empty()) return InvalidArgument(field + ": empty image");
  return bytes;
}

// `image` and the approach's earlier frames in `images`, at most
// max_recall_frames in all. Without `image`, images[0] takes its place.
Status ParseRecallImages(const json& body, const RequestLimits& limits,
                         RecallRequest& req) {
  IOM_ASSIGN_OR_RETURN(RegionImage main, ParseMainImage(body, "image", limits));
  auto it = body.find("images");
  if (it != body.end() && !it->is_null()) {
    if (!it->is_array()) return InvalidArgument("images: expected an array");
    const size_t total = it->size() + (main.bytes.empty() ? 0 : 1);
    if (total > limits.max_recall_frames) {
      return TooManyRecallFrames(limits, total);
    }
    for (size_t i = 0; i < it->size(); ++i) {
      IOM_ASSIGN_OR_RETURN(
          RegionImage frame,
          ParseRegionImage((*it)[i], "images[" + std::to_string(i) + "]",
                           limits));
      req.images.push_back(std::move(frame));
    }
  }
  UseFirstFrameAsImage(std::move(main), req);
  return Status::Ok();
}

StatusOr<RecallRequest> CheckRecallKey(RecallRequest req) {
  if (req.image.empty() && !req.object_key) {
    return InvalidArgument("image: required (or give object_key)");
  }
  return req;
}

// The fields of a recall other than its images.
Status ParseRecallFields(const json& body, const RequestLimits& limits,
                         RecallRequest& req) {
  IOM_ASSIGN_OR_RETURN(req.task,
                       RequiredString(body, "task", limits.max_string));
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> robot,
                       OptionalString(body, "robot_id", limits.max_string));
  req.robot_id = robot.value_or("");
  IOM_ASSIGN_OR_RETURN(req.object_key,
                       OptionalString(body, "object_key", limits.max_string));
  if (req.object_key && req.object_key->empty()) req.object_key.reset();
  IOM_ASSIGN_OR_RETURN(req.qr, ParseQrField(body));
  return Status::Ok();
}

}  // namespace

StatusOr<RecallRequest> ParseRecallRequest(const json& body,
                                           const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(CheckFields(
      body,
      {"task", "image", "images", "region", "robot_id", "object_key", "qr"},
      "body"));
  RecallRequest req;
  IOM_RETURN_IF_ERROR(ParseRecallFields(body, limits, req));
  IOM_RETURN_IF_ERROR(ParseRecallImages(body, limits, req));
  return CheckRecallKey(std::move(req));
}

StatusOr<RecallRequest> ParseRecallForm(const RecallForm& form,
                                        const RequestLimits& limits) {
  const json& fields = form.fields;
  IOM_RETURN_IF_ERROR(ExpectObject(fields));
  IOM_RETURN_IF_ERROR(CheckFields(
      fields, {"task", "region", "robot_id", "object_key", "qr"}, "body"));
  RecallRequest req;
  IOM_RETURN_IF_ERROR(ParseRecallFields(fields, limits, req));
  RegionImage main;
  if (form.image) {
    IOM_ASSIGN_OR_RETURN(main.bytes,
                         CheckRawImage(*form.image, "image", limits));
  }
  if (auto top = fields.find("region");
      top != fields.end() && !top->is_null()) {
    if (!form.image) return InvalidArgument("region: no image to apply it to");
    IOM_ASSIGN_OR_RETURN(main.region, ParseRegion(*top, "region", limits));
  }
  const size_t total = form.images.size() + (main.bytes.empty() ? 0 : 1);
  if (!form.images.empty() && total > limits.max_recall_frames) {
    return TooManyRecallFrames(limits, total);
  }
  for (size_t i = 0; i < form.images.size(); ++i) {
    RegionImage frame;
    IOM_ASSIGN_OR_RETURN(
        frame.bytes,
        CheckRawImage(form.images[i], "images[" + std::to_string(i) + "]",
                      limits));
    req.images.push_back(std::move(frame));
  }
  UseFirstFrameAsImage(std::move(main), req);
  return CheckRecallKey(std::move(req));
}

Status ApplyIdempotencyHeader(const std::string& value,
                              const RequestLimits& limits,
                              EncounterRequest& request) {
  if (request.idempotency_key) return Status::Ok();
  IOM_ASSIGN_OR_RETURN(request.idempotency_key,
                       OptionalString(json{{"idempotency_key", value}},
                                      "idempotency_key", limits.max_string));
  return Status::Ok();
}

StatusOr<EncounterRequest> ParseEncounterRequest(const json& body,
                                                 const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(
      CheckFields(body,
                  {"task", "robot_id", "recall_id", "instance_id", "object_key",
                   "idempotency_key", "first_frame", "region", "frames",
                   "operations", "actions", "success", "conditioned_on", "qr"},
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
  IOM_ASSIGN_OR_RETURN(req.qr, ParseQrField(body));
  IOM_ASSIGN_OR_RETURN(RegionImage first,
                       ParseMainImage(body, "first_frame", limits));
  if (first.bytes.empty() && !req.recall_id && !req.instance_id &&
      !req.object_key) {
    return InvalidArgument(
        "first_frame: required unless recall_id, instance_id or object_key "
        "identifies the instance");
  }
  req.first_frame = std::move(first.bytes);
  req.first_frame_region = std::move(first.region);
  if (auto it = body.find("frames"); it != body.end() && !it->is_null()) {
    if (!it->is_array()) return InvalidArgument("frames: expected an array");
    if (it->size() > limits.max_frames) {
      return Status(StatusCode::kPayloadTooLarge,
                    "frames: more than " + std::to_string(limits.max_frames));
    }
    for (size_t i = 0; i < it->size(); ++i) {
      IOM_ASSIGN_OR_RETURN(
          RegionImage frame,
          ParseRegionImage((*it)[i], "frames[" + std::to_string(i) + "]",
                           limits));
      req.frames.push_back(std::move(frame.bytes));
      req.frame_regions.push_back(std::move(frame.region));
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

StatusOr<Procedure> ParseProcedureOverride(const json& body,
                                           const RequestLimits& limits) {
  IOM_RETURN_IF_ERROR(ExpectObject(body));
  IOM_RETURN_IF_ERROR(CheckFields(body, {"procedure", "reason"}, "body"));
  auto it = body.find("procedure");
  if (it == body.end()) return InvalidArgument("procedure: required");
  IOM_ASSIGN_OR_RETURN(Procedure procedure,
                       ParseOpList(*it, "procedure", limits));
  if (procedure.empty()) return InvalidArgument("procedure: empty");
  return procedure;
}

json EncounterBodyJson(const EncounterRequest& r) {
  json out = {{"task", r.task},
              {"robot_id", r.robot_id},
              {"operations", codec::OperationsJson(r.operations)},
              {"success", r.success},
              {"frame_count", r.frames.size()}};
  if (!r.actions.empty()) out["actions"] = r.actions;
  if (r.conditioned_on) out["conditioned_on"] = *r.conditioned_on;
  if (r.recall_id) out["recall_id"] = *r.recall_id;
  if (r.instance_id) out["instance_id"] = *r.instance_id;
  if (r.object_key) out["object_key"] = *r.object_key;
  if (r.qr) out["qr"] = QrModeName(*r.qr);
  // Regions by stored frame (first_frame, then frames), for the work on
  // frames done after the answer.
  std::vector<const std::optional<FrameRegion>*> regions;
  if (!r.first_frame.empty()) regions.push_back(&r.first_frame_region);
  for (const auto& region : r.frame_regions) regions.push_back(&region);
  json stored = json::array();
  bool any = false;
  for (const auto* region : regions) {
    stored.push_back(*region ? RegionJson(**region) : json(nullptr));
    any = any || region->has_value();
  }
  if (any) out["frame_regions"] = stored;
  return out;
}

StatusOr<StoredEncounter> ParseStoredEncounter(std::string_view stored) {
  const json body = json::parse(stored, nullptr, false);
  if (!body.is_object()) return FailedPrecondition("stored body unreadable");
  StoredEncounter out;
  try {
    if (auto it = body.find("operations"); it != body.end()) {
      out.operations = codec::DecodeOperations(*it);
    }
    if (body.contains("actions")) {
      out.actions = body["actions"].get<std::vector<std::vector<double>>>();
    }
    if (body.contains("conditioned_on") && body["conditioned_on"].is_array()) {
      out.conditioned_on = body["conditioned_on"].get<Procedure>();
    }
  } catch (const json::exception& e) {
    return FailedPrecondition(std::string("stored body unreadable: ") +
                              e.what());
  }
  return out;
}

}  // namespace iom
