// Key views from the whole encounter (issue 11, parts 3 and 5): every
// posted frame is a candidate key view of the encounter's instance. The
// frames the answer did not need are keyed here, after the 201, by a
// durable "key_views" job queued in the encounter's own transaction: a post
// is acknowledged fast, and nothing acknowledged is lost (a crash before
// the job ran leaves it queued; one in the middle resumes at its progress).
#include <spdlog/spdlog.h>

#include "server/memory/frames.h"
#include "server/memory/memory_service.h"
#include "server/recog/image.h"

namespace iom::memory {

using json = nlohmann::json;

namespace {

json RegionJsonOrNull(const std::optional<FrameRegion>& region) {
  return region ? RegionJson(*region) : json(nullptr);
}

}  // namespace

class KeyViewJobHandler : public jobs::JobHandler {
 public:
  explicit KeyViewJobHandler(FlowDeps deps) : d_(deps) {}
  Status Run(const store::JobRecord& job) override;
  void GiveUp(const store::JobRecord& job, const Status& last) override {
    spdlog::error("key_views: encounter={} job={} gave_up error=\"{}\"",
                  job.encounter_id, job.id, last.ToString());
  }

 private:
  // What the encounter left for the job.
  struct Work {
    int64_t encounter_id = 0;
    std::optional<int64_t> instance_id;
    std::vector<std::string> frames;  // as stored, first frame 0
    std::vector<std::optional<FrameRegion>> regions;  // by stored frame
    std::vector<int64_t> pending;                     // stored frame indexes
    std::optional<QrMode> qr;
  };
  StatusOr<Work> Load(const store::JobRecord& job);
  // Keys one frame and stores it when it adds information. kNotFound when
  // the instance is gone.
  Status TakeFrame(const store::JobRecord& job, const Work& work,
                   int64_t index);
  static bool RepeatsAnEarlierFrame(const Work& work, int64_t index);
  Status Store(const store::JobRecord& job, const Work& work, int64_t index,
               const recog::PreparedImage& prepared,
               const KeyViewDecision& decision, int64_t* view_id);

  FlowDeps d_;
};

std::unique_ptr<jobs::JobHandler> MemoryService::MakeKeyViewJobHandler() {
  return std::make_unique<KeyViewJobHandler>(deps());
}

StatusOr<KeyViewJobHandler::Work> KeyViewJobHandler::Load(
    const store::JobRecord& job) {
  Work work;
  store::EncounterRecord encounter;
  IOM_RETURN_IF_ERROR(d_.store->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(encounter, txn.GetEncounter(job.encounter_id));
    if (!encounter.instance_id) return Status::Ok();  // instance deleted
    IOM_ASSIGN_OR_RETURN(work.frames, txn.GetEncounterFrames(encounter.id));
    return Status::Ok();
  }));
  work.encounter_id = encounter.id;
  work.instance_id = encounter.instance_id;
  const json body = json::parse(encounter.body, nullptr, false);
  if (!body.is_object()) return FailedPrecondition("stored body unreadable");
  for (const json& i : body.value("key_view_frames", json::array())) {
    if (i.is_number_integer()) work.pending.push_back(i.get<int64_t>());
  }
  work.regions.resize(work.frames.size());
  const json regions = body.value("frame_regions", json::array());
  for (size_t i = 0; i < regions.size() && i < work.regions.size(); ++i) {
    if (regions[i].is_null()) continue;
    StatusOr<FrameRegion> region = ParseRegion(regions[i], "region", {});
    if (region.ok()) work.regions[i] = std::move(region).value();
  }
  if (body.contains("qr") && body["qr"].is_string()) {
    work.qr = ParseQrMode(body["qr"].get<std::string>());
  }
  return work;
}

Status KeyViewJobHandler::Run(const store::JobRecord& job) {
  IOM_ASSIGN_OR_RETURN(Work work, Load(job));
  if (!work.instance_id) return Status::Ok();
  for (int64_t index : work.pending) {
    if (index < job.progress) continue;  // taken before a crash
    if (RepeatsAnEarlierFrame(work, index)) {
      ++d_.stats->key_view_frames_skipped;
      continue;
    }
    Status taken = TakeFrame(job, work, index);
    if (taken.code() == StatusCode::kNotFound) return Status::Ok();
    IOM_RETURN_IF_ERROR(taken);
  }
  return Status::Ok();
}

// A robot standing still posts the same frame again: it cannot add a view
// the first copy did not, so it is not keyed twice.
bool KeyViewJobHandler::RepeatsAnEarlierFrame(const Work& work, int64_t index) {
  if (index < 0 || index >= static_cast<int64_t>(work.frames.size())) {
    return false;
  }
  for (int64_t j = 0; j < index; ++j) {
    if (work.frames[j] == work.frames[index] &&
        RegionJsonOrNull(work.regions[j]) ==
            RegionJsonOrNull(work.regions[index])) {
      return true;
    }
  }
  return false;
}

Status KeyViewJobHandler::TakeFrame(const store::JobRecord& job,
                                    const Work& work, int64_t index) {
  if (index < 0 || index >= static_cast<int64_t>(work.frames.size())) {
    return Status::Ok();
  }
  const std::string field = "frame " + std::to_string(index);
  const FrameRef ref{work.frames[index], &work.regions[index], field,
                     field + " region"};
  StatusOr<recog::PreparedImage> prepared =
      PrepareFrame(*d_.recognizer, ref, work.qr, /*key_view_jpeg=*/false);
  if (!prepared.ok()) {
    // The frame passed the gate before it was stored; one the decoder
    // refuses now would be refused on every retry.
    spdlog::warn("key_views: encounter={} {} skipped error=\"{}\"",
                 work.encounter_id, field, prepared.status().ToString());
    return Status::Ok();
  }
  const int64_t instance = *work.instance_id;
  std::unique_lock<std::mutex> lock = d_.key_views->Lock(instance);
  const KeyViewDecision decision =
      d_.key_views->Decide(instance, prepared->key);
  if (decision.action == KeyViewDecision::kSkip) {
    ++d_.stats->key_view_frames_skipped;
    return Status::Ok();
  }
  int64_t view_id = 0;
  IOM_RETURN_IF_ERROR(Store(job, work, index, *prepared, decision, &view_id));
  Status added = d_.recognizer->AddView(instance, view_id, prepared->key);
  if (!added.ok()) {
    spdlog::error("key_views: instance={} key_view={} index_add_failed=\"{}\"",
                  instance, view_id, added.ToString());
    return Status::Ok();
  }
  ++(decision.action == KeyViewDecision::kAdd ? d_.stats->key_views_added
                                              : d_.stats->key_views_replaced);
  return Status::Ok();
}

// The view and the job's progress in one transaction: a job resumed after
// a crash starts after the last frame it stored.
Status KeyViewJobHandler::Store(const store::JobRecord& job, const Work& work,
                                int64_t index,
                                const recog::PreparedImage& prepared,
                                const KeyViewDecision& decision,
                                int64_t* view_id) {
  IOM_ASSIGN_OR_RETURN(
      std::string jpeg,
      d_.key_views->Jpeg(work.frames[index], work.regions[index]));
  const std::string descriptor = recog::EncodeKeyView(prepared.key);
  return d_.store->Write([&](store::WriteTxn& txn) -> Status {
    if (decision.action == KeyViewDecision::kReplace) {
      *view_id = decision.replace_view_id;
      IOM_RETURN_IF_ERROR(txn.ReplaceKeyView(*view_id, descriptor, jpeg,
                                             work.encounter_id, index));
    } else {
      IOM_ASSIGN_OR_RETURN(*view_id,
                           txn.AddKeyView(*work.instance_id, descriptor, jpeg,
                                          work.encounter_id, index));
    }
    return txn.SetJobProgress(job.id, index + 1);
  });
}

}  // namespace iom::memory
