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

 private:
  recog::Recognizer* recognizer_;
  std::array<std::mutex, 64> locks_;  // striped by instance id
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_KEY_VIEW_GATE_H_
