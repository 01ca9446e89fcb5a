// The REST API v1 of iomd (docs/api.md, proto/openapi.yaml) as plain C++
// values: what iom::client::Client sends and what it answers.
//
// Conventions:
//  - Images are encoded bytes (a JPEG or PNG file's contents); the client
//    base64-encodes them for the wire.
//  - A procedure is a list of operation names of the task ("release-latch").
//  - Times are the daemon's ISO-8601 UTC strings ("2026-01-02T03:04:05.678Z").
//  - Every answer keeps `raw_json`, the daemon's JSON body verbatim, so that
//    fields this version of the client does not model stay reachable.
//
// Thread-safety: value types.
#ifndef IOM_CLIENT_TYPES_H_
#define IOM_CLIENT_TYPES_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

// proto/procedure.h, copied here by the build and installed with the
// client: the one vocabulary of iomd and its clients.
#include "iom/procedure.h"

namespace iom::client {

// The shared vocabulary (proto/procedure.h): a procedure is a list of op
// names; ExecutedOp and Outcome are the encounter log's.
using ::iom::ExecutedOp;
using ::iom::Outcome;
using ::iom::OutcomeName;
using ::iom::ParseOutcome;
using ::iom::Procedure;

struct Candidate {
  int64_t instance_id = 0;
  double score = 0;
};

// Where in a frame the object is, when the robot already knows: a
// detector's box, or a segmentation mask. The daemon computes the key on
// it; a region outside the frame, empty, or a mask of another size is 400.
struct Region {
  struct Box {
    double x = 0;  // pixels of the frame as sent, from its top-left corner
    double y = 0;
    double width = 0;
    double height = 0;
  };
  std::optional<Box> box;
  std::string mask_png;  // a PNG of the frame's size, nonzero on the object
};

// Whether the daemon looks for a QR code in the frames; unset: the
// deployment's default.
enum class QrMode { kNever, kAuto, kAlways };
// "never" | "auto" | "always".
const char* QrModeName(QrMode mode);

// One more frame of a recall, with its region.
struct RecallFrame {
  std::string image;  // encoded JPEG/PNG bytes
  std::optional<Region> region;
};

// POST /v1/recall. Give an image, an object_key, or both (the key wins).
// Fields added after the first release carry default initializers, so
// code that fills the older ones positionally still compiles warning-free.
struct RecallRequest {
  std::string task;
  std::string image;  // encoded JPEG/PNG bytes; may be empty with object_key
  std::string robot_id;
  std::optional<std::string> object_key;
  std::optional<Region> region = std::nullopt;  // of `image`
  // Earlier frames of the same approach (the daemon fuses the evidence);
  // with `image`, at most the daemon's --max-recall-frames (default 3).
  std::vector<RecallFrame> images = {};
  std::optional<QrMode> qr = std::nullopt;
};

struct RecallResult {
  int64_t recall_id = 0;  // pass to EncounterRequest::recall_id
  std::string task;
  bool hit = false;
  std::optional<int64_t> instance_id;  // set on a hit
  Procedure procedure;                 // the stored procedure, or the probe
  std::string kind;                    // "recalled" | "probe"
  double confidence = 0;
  std::vector<Candidate> candidates;
  std::string key_source;  // "object_key" | "qr" | "appearance" | "none"
  bool ambiguous = false;  // the key is perceptually aliased
  std::string reason;
  std::string raw_json;
};

// POST /v1/encounters. The instance is the one named by instance_id, else
// the recall's, else object_key's, else the one recognised in first_frame;
// failing all, a new instance keyed on first_frame.
struct EncounterRequest {
  std::string task;
  std::string robot_id;
  std::optional<int64_t> recall_id;
  std::optional<int64_t> instance_id;
  std::optional<std::string> object_key;
  // Makes the post safe to retry: the daemon answers a repeated key with the
  // first post's result. Left empty, the client generates one per call.
  std::optional<std::string> idempotency_key;
  std::string first_frame;          // encoded bytes; may be empty with an id
  std::vector<std::string> frames;  // encoded bytes
  std::vector<ExecutedOp> operations;
  std::vector<std::vector<double>> actions;  // per step, any dimension
  bool success = false;
  std::optional<Procedure> conditioned_on;  // the procedure the robot ran
  // Added after the first release (hence last, with initializers).
  std::optional<Region> first_frame_region = std::nullopt;
  // Empty, or one per frame (nullopt: the whole frame).
  std::vector<std::optional<Region>> frame_regions = {};
  std::optional<QrMode> qr = std::nullopt;
};

struct SelfCorrection {
  Procedure previous;
  bool replaced = false;  // false: contradiction recorded, procedure kept
  std::string reason;
};

struct EncounterResult {
  int64_t encounter_id = 0;
  std::optional<int64_t> instance_id;
  bool created_instance = false;
  // "instance_id" | "recall" | "object_key" | "qr" | "appearance" | "new"
  std::string resolved_by;
  std::string distillation;  // "done" | "pending" | "failed" | "skipped"
  std::optional<Procedure> procedure;  // set when distillation is "done"
  std::string detail;
  bool key_view_added = false;  // first_frame became a key view now
  // Frames queued to be keyed after the answer (each may become a key view).
  int64_t key_views_pending = 0;
  std::optional<SelfCorrection> self_correction;
  bool ambiguous = false;
  // The idempotency key was seen before: this is the first post's result
  // (HTTP 200 instead of 201).
  bool replayed = false;
  std::string idempotency_key;  // the key sent (given or generated)
  std::string raw_json;
};

struct DistillJob {
  int64_t id = 0;
  std::string state;  // "queued" | "running" | "done" | "failed"
  int64_t attempts = 0;
  std::string next_run_at;
  std::string last_error;
};

// GET /v1/encounters/{id}: the stored encounter (without its images).
struct Encounter {
  int64_t encounter_id = 0;
  std::string task;
  std::string robot_id;
  std::optional<int64_t> recall_id;
  std::optional<int64_t> instance_id;
  std::vector<ExecutedOp> operations;
  bool success = false;
  std::optional<Procedure> conditioned_on;
  int64_t frame_count = 0;
  std::optional<int64_t> action_count;
  std::string distillation;
  std::optional<Procedure> procedure;
  std::string detail;
  std::optional<std::string> idempotency_key;
  std::optional<DistillJob> job;  // set when a VLM distillation was queued
  std::string created_at;
  std::string updated_at;
  std::string raw_json;
};

// One task's current procedure for an instance.
struct StoredProcedure {
  Procedure procedure;
  std::string source;  // "rule" | "vlm" | "manual"
  int64_t version = 0;
  std::string updated_at;
  int64_t contradictions = 0;
  bool ambiguous = false;
  std::optional<std::string> model;  // the VLM that distilled it
  // What a recall answers now (differs from `procedure` for tasks whose
  // state persists between encounters). Only on GetInstance.
  std::optional<Procedure> recalled;
  std::string state_json;  // the distilled hidden state, "" if none
  std::string raw_json;
};

struct ExplicitKey {
  std::string kind;  // "object_key" | "qr"
  std::string value;
};

// GET /v1/instances/{id}.
struct Instance {
  int64_t instance_id = 0;
  std::optional<std::string> label;
  std::string created_at;
  std::string updated_at;
  std::map<std::string, StoredProcedure> procedures;  // by task name
  int64_t encounters = 0;
  std::vector<int64_t> recent_encounters;  // newest first, at most 10
  int64_t key_views = 0;
  std::vector<ExplicitKey> explicit_keys;
  bool ambiguous = false;
  std::string raw_json;
};

// One row of GET /v1/instances.
struct InstanceSummary {
  int64_t instance_id = 0;
  std::optional<std::string> label;
  std::string created_at;
  std::string updated_at;
  std::map<std::string, Procedure> procedures;  // by task name
};

struct InstancePage {
  std::vector<InstanceSummary> data;
  std::optional<std::string> next_cursor;  // pass back for the next page
  std::string raw_json;
};

struct HistoryEntry {
  int64_t version = 0;
  std::string task;
  Procedure procedure;
  std::optional<Procedure> previous;
  std::string source;
  std::string reason;
  std::optional<int64_t> encounter_id;
  std::optional<std::string> model;
  std::string created_at;
};

// GET /v1/instances/{id}/history: oldest first.
struct History {
  int64_t instance_id = 0;
  std::vector<HistoryEntry> data;
  std::string raw_json;
};

// GET /v1/instances/{id}/image.
struct Image {
  std::string content_type;  // "image/jpeg"
  std::string bytes;
};

// One row of GET /v1/tasks.
struct TaskSummary {
  std::string name;
  std::string instruction;
  std::string origin;  // "builtin" | "directory" | "registered"
  std::vector<Procedure> procedures;
  std::vector<Procedure> probes;
  int64_t hidden_states = 0;
};

struct TaskList {
  std::vector<TaskSummary> data;
  std::string raw_json;
};

// GET/PUT /v1/tasks/{name}: the task model as the daemon holds it.
struct TaskDocument {
  std::string name;
  std::string instruction;
  std::vector<Procedure> procedures;
  std::vector<Procedure> probes;
  std::string raw_json;  // the whole task JSON, with "hidden_states"
};

// GET /healthz, GET /readyz.
struct ProbeStatus {
  std::string status;  // "ok" | "ready"
  std::string raw_json;
};

// GET /v1/version.
struct VersionInfo {
  std::string iomd;  // "0.1.0"
  std::string api;   // "v1"
  int64_t schema_version = 0;
  int64_t tasks = 0;
  std::string vlm;  // the VLM model, "" without one
  std::string raw_json;
};

// POST /v1/admin/backup: a consistent copy of the database on the daemon's
// host.
struct BackupResult {
  std::string path;
  int64_t bytes = 0;
  std::string raw_json;
};

}  // namespace iom::client

#endif  // IOM_CLIENT_TYPES_H_
