// KeyViewGate: whether a candidate frame becomes a key view of an instance,
// and the stripe locks that serialise decide-write-index per instance. The
// encounter flow (the first frame, before the answer) and the key_views job
// (the other frames, after it) share one gate, owned by MemoryService.
//
// Ownership: borrows the recognizer, which must outlive the gate.
// Thread-safety: every method may be called concurrently; Decide and the
// store write that follows it belong under Lock(instance_id).
#ifndef IOM_SERVER_MEMORY_KEY_VIEW_GATE_H_
#define IOM_SERVER_MEMORY_KEY_VIEW_GATE_H_

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "proto/frame.h"
#include "proto/status.h"
#include "server/recog/recognizer.h"

namespace iom::memory {

// What to do with a candidate key view of an instance.
struct KeyViewDecision {
  enum Action { kAdd, kReplace, kSkip };
  Action action = kSkip;
  int64_t replace_view_id = 0;  // for kReplace
};

class KeyViewGate {
 public:
  explicit KeyViewGate(recog::Recognizer* recognizer)
      : recognizer_(recognizer) {}

  // Whether `key` should become a view of the instance, and in place of
  // which. Call under Lock(instance_id).
  KeyViewDecision Decide(int64_t instance_id, const recog::KeyView& key) const;
  // Serialises decide-write-index of one instance's key views.
  std::unique_lock<std::mutex> Lock(int64_t instance_id);
  // The stored image of a key view: the frame (with a region, the region's
  // bounding box), longest side at most key_view_jpeg_max_side.
  StatusOr<std::string> Jpeg(std::string_view frame,
                             const std::optional<FrameRegion>& region) const;

  // The pre-filter before a full key (docs/reliability.md#ingest): a frame
  // whose thumbnail is as close as kNearDuplicate to one already judged for
  // the instance (kept or skipped) cannot change the decision, so it is not
  // keyed. Thumbnails live in memory only (a bounded cache: the last
  // kThumbsPerInstance of the last kThumbInstances instances); after a
  // restart frames are simply keyed again.
  static constexpr int kThumbWidth = 16;
  static constexpr int kThumbHeight = 12;
  static constexpr double kNearDuplicate = 2.0;  // mean |grey difference|
  static constexpr size_t kThumbsPerInstance = 16;
  static constexpr size_t kThumbInstances = 4096;
  // Errors: those of recog::FrameThumbnail (the frame is then keyed).
  StatusOr<std::string> Thumbnail(std::string_view frame) const;
  static double ThumbnailDistance(std::string_view a, std::string_view b);
  bool JudgedAlike(int64_t instance_id, std::string_view thumbnail) const;
  void RememberJudged(int64_t instance_id, std::string thumbnail);

 private:
  recog::Recognizer* recognizer_;
  std::array<std::mutex, 64> locks_;  // striped by instance id
  mutable std::mutex thumbs_mu_;
  std::map<int64_t, std::deque<std::string>> thumbs_;  // guarded by thumbs_mu_
  std::deque<int64_t> thumb_order_;  // instances, oldest first; thumbs_mu_
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_KEY_VIEW_GATE_H_
