// Key views from the whole encounter (issue 11, parts 3 and 5): every
// posted frame is a candidate key view of the encounter's instance. The
// frames the answer did not need are keyed here, after the 201, by a
// durable "key_views" job queued in the encounter's own transaction: a post
// is acknowledged fast, and nothing acknowledged is lost (a crash before
// the job ran leaves it queued; one in the middle resumes at its progress).
#include <spdlog/spdlog.h>

#include <algorithm>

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
  };
  // A frame that passed the pre-filter, and its thumbnail (empty: none).
  struct Candidate {
    int64_t index = 0;
    std::string thumbnail;
  };
  StatusOr<Work> Load(const store::JobRecord& job);
  // The frames worth a full key: not yet taken, not a repeat, not near
  // identical to a frame already judged, at most max_key_view_frames.
  std::vector<Candidate> Choose(const store::JobRecord& job, const Work& work);
  std::string ThumbnailOf(const Work& work, int64_t index) const;
  // Keys one frame and stores it when it adds information. kNotFound when
  // the instance is gone.
  Status TakeFrame(const store::JobRecord& job, const Work& work,
                   Candidate candidate);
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
  return work;
}

Status KeyViewJobHandler::Run(const store::JobRecord& job) {
  IOM_ASSIGN_OR_RETURN(Work work, Load(job));
  if (!work.instance_id) return Status::Ok();
  for (Candidate& candidate : Choose(job, work)) {
    Status taken = TakeFrame(job, work, std::move(candidate));
    if (taken.code() == StatusCode::kNotFound) return Status::Ok();
    IOM_RETURN_IF_ERROR(taken);
  }
  return Status::Ok();
}

std::string KeyViewJobHandler::ThumbnailOf(const Work& work,
                                           int64_t index) const {
  // A region makes the frame another candidate than its whole picture.
  if (work.regions[index]) return "";
  StatusOr<std::string> t = d_.key_views->Thumbnail(work.frames[index]);
  return t.ok() ? std::move(t).value() : "";
}

std::vector<KeyViewJobHandler::Candidate> KeyViewJobHandler::Choose(
    const store::JobRecord& job, const Work& work) {
  const auto size = static_cast<int64_t>(work.frames.size());
  const int64_t instance = *work.instance_id;
  // Frames of this encounter judged on the answer's path (not pending).
  std::vector<std::string> judged;
  for (int64_t i = 0; i < size; ++i) {
    if (std::find(work.pending.begin(), work.pending.end(), i) ==
        work.pending.end()) {
      judged.push_back(ThumbnailOf(work, i));
    }
  }
  std::vector<Candidate> kept;
  for (int64_t index : work.pending) {
    if (index < job.progress || index < 0 || index >= size) continue;
    Candidate c{index, ""};
    bool alike = RepeatsAnEarlierFrame(work, index);
    if (!alike) {
      c.thumbnail = ThumbnailOf(work, index);
      alike = !c.thumbnail.empty() &&
              (d_.key_views->JudgedAlike(instance, c.thumbnail) ||
               std::any_of(judged.begin(), judged.end(), [&](auto& t) {
                 return KeyViewGate::ThumbnailDistance(t, c.thumbnail) <=
                        KeyViewGate::kNearDuplicate;
               }));
    }
    if (alike) {
      ++d_.stats->key_view_frames_skipped;
      continue;
    }
    judged.push_back(c.thumbnail);
    kept.push_back(std::move(c));
  }
  // The cap counts the frames keyed on the answer's path too. Over it:
  // frames spread over the encounter (neighbours are the most alike),
  // always its first and last.
  const size_t keyed_before = work.frames.size() > work.pending.size()
                                  ? work.frames.size() - work.pending.size()
                                  : 0;
  const auto limit = static_cast<size_t>(d_.config->max_key_view_frames);
  const size_t cap = limit > keyed_before ? limit - keyed_before : 0;
  if (kept.size() <= cap) return kept;
  if (cap == 0) {
    d_.stats->key_view_frames_skipped += static_cast<int64_t>(kept.size());
    return {};
  }
  std::vector<Candidate> spread;
  for (size_t i = 0; i < cap; ++i) {
    const size_t at =
        cap == 1 ? 0 : (i * (kept.size() - 1) + (cap - 1) / 2) / (cap - 1);
    spread.push_back(std::move(kept[at]));
  }
  d_.stats->key_view_frames_skipped +=
      static_cast<int64_t>(kept.size() - spread.size());
  return spread;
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
                                    const Work& work, Candidate candidate) {
  const int64_t index = candidate.index;
  const std::string field = "frame " + std::to_string(index);
  const FrameRef ref{work.frames[index], &work.regions[index], field,
                     field + " region"};
  StatusOr<recog::PreparedImage> prepared =
      // No QR pass: a code is read on the answer's path, where it names
      // the instance; here only the key is needed.
      PrepareFrame(*d_.recognizer, ref, QrMode::kNever,
                   /*key_view_jpeg=*/false);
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
  if (!candidate.thumbnail.empty()) {
    d_.key_views->RememberJudged(instance, std::move(candidate.thumbnail));
  }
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
