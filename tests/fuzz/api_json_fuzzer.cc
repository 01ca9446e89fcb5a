// Request bodies of POST /v1/recall, POST /v1/encounters and
// PUT /v1/instances/{id}/procedures/{task}, exactly as the routes read
// them: bounded JSON parse, then the typed parsers. Whatever parses must
// also serialise back (the encounter is stored as JSON text).
#include <string_view>

#include "proto/api.h"
#include "proto/json_util.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {

int FuzzApiJson(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  StatusOr<nlohmann::json> body = ParseJsonBounded(text, 32);
  if (!body.ok()) return 0;
  // Small caps so that the fuzzer reaches the limit checks quickly.
  RequestLimits limits;
  limits.max_string = 64;
  limits.max_image_bytes = 4096;
  limits.max_frames = 4;
  limits.max_operations = 16;
  limits.max_actions = 64;
  limits.max_action_dims = 8;
  for (const RequestLimits& l : {RequestLimits(), limits}) {
    StatusOr<RecallRequest> recall = ParseRecallRequest(*body, l);
    if (recall.ok()) {
      IOM_FUZZ_CHECK(!recall->task.empty());
      IOM_FUZZ_CHECK(recall->task.size() <= l.max_string);
    }
    StatusOr<EncounterRequest> encounter = ParseEncounterRequest(*body, l);
    if (encounter.ok()) {
      IOM_FUZZ_CHECK(encounter->frames.size() <= l.max_frames);
      IOM_FUZZ_CHECK(encounter->operations.size() <= l.max_operations);
      // What the store keeps; must not throw (e.g. on a bad UTF-8 string).
      const std::string stored = EncounterBodyJson(*encounter).dump();
      IOM_FUZZ_CHECK(ParseJsonBounded(stored, 32).ok());
    }
    StatusOr<Procedure> procedure = ParseProcedureOverride(*body, l);
    if (procedure.ok()) IOM_FUZZ_CHECK(!procedure->empty());
  }
  if (body->is_object()) {
    for (const auto& [key, value] : body->items()) {
      (void)ParseImageField(value, key, limits);
    }
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzApiJson)
