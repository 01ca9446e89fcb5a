// RecallFlow (recall_flow.h): identify the instance, then answer its
// procedure or the task's uncovering probe (the paper's Eq. for ℳ(φ(x))).
#include "server/memory/recall_flow.h"

#include <spdlog/spdlog.h>

#include "server/memory/frames.h"
#include "server/memory/instance_state.h"
#include "server/memory/memory_service.h"
#include "server/memory/recall_log.h"
#include "server/vlm/client.h"
#include "server/vlm/prompt_builder.h"

namespace iom::memory {

using json = nlohmann::json;

struct RecallFlow::Key {
  std::string source = "none";  // object_key | qr | appearance | none
  recog::Recognition recognition;
  json verifier = nullptr;
};

namespace {

recog::Recognition ExplicitHit(int64_t instance_id, const std::string& what) {
  recog::Recognition r;
  r.hit = true;
  r.instance_id = instance_id;
  r.confidence = 1.0;
  r.candidates.push_back({instance_id, 1.0, 0, 0});
  r.reason = what + " names instance " + std::to_string(instance_id);
  return r;
}

recog::Recognition ExplicitMiss(const std::string& what) {
  recog::Recognition r;
  r.reason = what + " is not known yet";
  return r;
}

// The recall's frames: `image`, then the approach's earlier `images`.
std::vector<FrameRef> RecallFrames(const RecallRequest& r) {
  std::vector<FrameRef> out;
  out.push_back({r.image, &r.region, "image", "region"});
  for (size_t i = 0; i < r.images.size(); ++i) {
    const std::string at = "images[" + std::to_string(i) + "]";
    out.push_back({r.images[i].bytes, &r.images[i].region, at, at + ".region"});
  }
  return out;
}

}  // namespace

// Every frame is gated and its region checked before any is decoded: a bad
// last frame costs nothing. The QR code of any frame is an explicit key.
StatusOr<std::vector<recog::KeyView>> RecallFlow::PrepareFrames(
    const RecallRequest& request, std::optional<std::string>* qr_payload) {
  const std::vector<FrameRef> frames = RecallFrames(request);
  const recog::ImageLimits& limits = d_.recognizer->config().limits;
  for (const FrameRef& frame : frames) {
    IOM_RETURN_IF_ERROR(InspectFrame(frame, limits).status());
  }
  std::vector<recog::KeyView> keys;
  for (const FrameRef& frame : frames) {
    IOM_ASSIGN_OR_RETURN(recog::PreparedImage prepared,
                         PrepareFrame(*d_.recognizer, frame, request.qr,
                                      /*key_view_jpeg=*/false));
    if (prepared.qr_payload && !*qr_payload) *qr_payload = prepared.qr_payload;
    keys.push_back(std::move(prepared.key));
  }
  return keys;
}

// The evidence of all frames of the approach, fused.
recog::Recognition RecallFlow::RecognizeFrames(
    const std::vector<recog::KeyView>& keys) const {
  // The recognizer fuses the frames of one approach per instance (colour
  // averaged, the best verification kept), so a view that one frame misses
  // and another verifies is still recalled.
  return d_.recognizer->Recognize(std::span<const recog::KeyView>(keys));
}

StatusOr<RecallFlow::Key> RecallFlow::Identify(const RecallRequest& request,
                                               const Task& task) {
  Key key;
  auto lookup = [&](const std::string& kind,
                    const std::string& value) -> Status {
    std::optional<int64_t> id;
    IOM_RETURN_IF_ERROR(d_.store->Read([&](store::ReadTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.FindInstanceByExplicitKey(kind, value));
      return Status::Ok();
    }));
    key.source = kind;
    key.recognition = id ? ExplicitHit(*id, kind) : ExplicitMiss(kind);
    ++d_.stats->recall_explicit_key;
    return Status::Ok();
  };
  if (request.object_key) {
    IOM_RETURN_IF_ERROR(lookup("object_key", *request.object_key));
    return key;
  }
  std::optional<std::string> qr;
  IOM_ASSIGN_OR_RETURN(std::vector<recog::KeyView> keys,
                       PrepareFrames(request, &qr));
  if (qr) {
    IOM_RETURN_IF_ERROR(lookup("qr", *qr));
    return key;
  }
  key.source = "appearance";
  key.recognition = RecognizeFrames(keys);
  if (d_.config->recall_verifier == RecallVerifier::kVlm && d_.vlm &&
      !key.recognition.candidates.empty()) {
    VerifyWithVlm(request, task, key);
  }
  return key;
}

// Shows the VLM the query and each shortlisted instance's key view and fuses
// its answer with the appearance score. A slow or failing VLM never blocks
// past its deadline: recall then stands on appearance alone, and says so.
void RecallFlow::VerifyWithVlm(const RecallRequest& request, const Task& task,
                               Key& key) {
  recog::Recognition& r = key.recognition;
  vlm::RecallInput input;
  input.instruction = task.instruction();
  input.query_image = request.image;
  std::vector<recog::Candidate> shown;
  Status read = d_.store->Read([&](store::ReadTxn& txn) -> Status {
    for (const recog::Candidate& c : r.candidates) {
      StatusOr<std::string> jpeg = txn.GetFirstKeyViewJpeg(c.instance_id);
      if (!jpeg.ok()) continue;
      input.candidate_images.push_back(std::move(jpeg).value());
      shown.push_back(c);
      if (shown.size() >= 8) break;
    }
    return Status::Ok();
  });
  StatusOr<vlm::Choice> choice = read;
  if (read.ok() && !shown.empty()) {
    StatusOr<vlm::ChoiceRequest> prompt =
        vlm::BuildRecallRequest(input, vlm::PromptLimits{});
    choice = prompt.ok() ? d_.vlm->Choose(*prompt,
                                          d_.clock->NowMs() +
                                              d_.config->recall_vlm_deadline_ms)
                         : StatusOr<vlm::Choice>(prompt.status());
  }
  if (!choice.ok() || shown.empty()) {
    ++d_.stats->recall_vlm_fallbacks;
    key.verifier = {{"used", "vlm"},
                    {"status", "fallback"},
                    {"detail", choice.ok() ? std::string("no key views")
                                           : choice.status().ToString()}};
    return;
  }
  const double w = d_.config->vlm_recall_weight;
  std::optional<int64_t> best;
  double best_score = 0;
  for (size_t i = 0; i < shown.size(); ++i) {
    const bool chosen = choice->index && *choice->index == static_cast<int>(i);
    const double fused = (1 - w) * shown[i].score + (chosen ? w : 0.0);
    if (fused > best_score) {
      best_score = fused;
      best = shown[i].instance_id;
    }
  }
  r.hit = best && best_score >= d_.recognizer->config().accept_threshold;
  r.instance_id = r.hit ? best : std::nullopt;
  r.confidence = best_score;
  key.verifier = {
      {"used", "vlm"},
      {"status", "ok"},
      {"choice",
       choice->index ? json(shown[*choice->index].instance_id) : json("none")}};
}

StatusOr<RecallReply> RecallFlow::Run(const RecallRequest& request) {
  IOM_ASSIGN_OR_RETURN(std::shared_ptr<const Task> task,
                       d_.FindTask(request.task));
  IOM_ASSIGN_OR_RETURN(Key key, Identify(request, *task));
  const recog::Recognition& r = key.recognition;
  store::RecallRecord record;
  record.task = task->name();
  record.robot_id = request.robot_id;
  record.hit = r.hit;
  record.instance_id = r.instance_id;
  record.confidence = r.confidence;
  for (const recog::Candidate& c : r.candidates) {
    record.candidates.push_back({c.instance_id, c.score});
  }
  record.kind = store::RecallKind::kProbe;
  record.procedure = task->probes().front();
  record.detail = r.reason;
  bool ambiguous = false;
  IOM_RETURN_IF_ERROR(d_.store->Write([&](store::WriteTxn& txn) -> Status {
    if (r.hit) {
      IOM_ASSIGN_OR_RETURN(std::optional<store::ProcedureRecord> stored,
                           txn.GetProcedure(*r.instance_id, task->name()));
      if (stored) {
        record.kind = store::RecallKind::kRecalled;
        record.procedure = ProcedureToRecall(*task, *stored);
        ambiguous = stored->ambiguous;
      }
    }
    record.evidence =
        RecallEvidenceJson(
            key.source, key.recognition, key.verifier,
            request.image.empty() ? 0 : 1 + request.images.size(), ambiguous)
            .dump();
    IOM_ASSIGN_OR_RETURN(record.id, txn.InsertRecall(record));
    return Status::Ok();
  }));
  ++(r.hit ? d_.stats->recall_hits : d_.stats->recall_misses);
  RecallReply out;
  out.recall_id = record.id;
  out.task = task->name();
  out.hit = r.hit;
  out.instance_id = r.instance_id;
  out.procedure = record.procedure;
  out.kind = record.kind;
  out.confidence = r.confidence;
  out.candidates = record.candidates;
  out.key_source = key.source;
  out.frames = request.image.empty() ? 0 : 1 + request.images.size();
  out.ambiguous = ambiguous;
  out.reason = r.reason;
  out.verifier = key.verifier;
  return out;
}

}  // namespace iom::memory
