// FlowDeps: what the recall, encounter, distill and key-view flows borrow,
// spelled out instead of reached through `friend` access to MemoryService.
// MemoryService owns the parts and the counters and hands each flow a
// FlowDeps (MemoryService::deps()); a test may build one from its own parts.
//
// Ownership: every pointer is borrowed and must outlive the flow.
// Thread-safety: the pointees are thread-safe (store, recognizer, catalog,
// gate, atomic counters); the struct itself is copied per flow.
#ifndef IOM_SERVER_MEMORY_FLOW_DEPS_H_
#define IOM_SERVER_MEMORY_FLOW_DEPS_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "proto/clock.h"
#include "proto/status.h"
#include "proto/task.h"
#include "server/distill/distiller.h"
#include "server/memory/key_view_gate.h"
#include "server/memory/memory_config.h"
#include "server/memory/task_catalog.h"
#include "server/recog/recognizer.h"
#include "server/store/store.h"

namespace iom::vlm {
class VlmClient;
}

namespace iom::memory {

// Counters for /metrics; monotonic.
struct MemoryStats {
  std::atomic<int64_t> recall_hits{0};
  std::atomic<int64_t> recall_misses{0};
  std::atomic<int64_t> recall_explicit_key{0};
  std::atomic<int64_t> recall_vlm_fallbacks{0};
  std::atomic<int64_t> encounters{0};
  std::atomic<int64_t> encounters_replayed{0};
  std::atomic<int64_t> instances_created{0};
  std::atomic<int64_t> key_views_added{0};
  std::atomic<int64_t> key_views_replaced{0};
  std::atomic<int64_t> key_view_frames_queued{0};
  std::atomic<int64_t> key_view_frames_skipped{0};
  std::atomic<int64_t> distill_done{0};
  std::atomic<int64_t> distill_pending{0};
  std::atomic<int64_t> distill_skipped{0};
  std::atomic<int64_t> distill_failed{0};
  std::atomic<int64_t> self_corrections{0};
  std::atomic<int64_t> ambiguous_marked{0};
  std::atomic<int64_t> vlm_rule_disagreements{0};
};

// The durable job that keys an encounter's frames after the answer.
inline constexpr char kKeyViewsJob[] = "key_views";

struct FlowDeps {
  store::Store* store = nullptr;
  recog::Recognizer* recognizer = nullptr;
  const TaskCatalog* catalog = nullptr;
  const Clock* clock = nullptr;
  const MemoryConfig* config = nullptr;
  MemoryStats* stats = nullptr;
  KeyViewGate* key_views = nullptr;
  vlm::VlmClient* vlm = nullptr;                   // nullptr: no VLM
  distill::VlmDistiller* vlm_distiller = nullptr;  // set with `vlm`
  // Wake the job runners after a commit that queued their kind of job;
  // an empty function (or nullptr) wakes nobody.
  const std::function<void()>* job_notifier = nullptr;
  const std::function<void()>* key_view_notifier = nullptr;

  // The task named by a request; kUnprocessable when the catalog lacks it.
  StatusOr<std::shared_ptr<const Task>> FindTask(const std::string& name) const;
  static void Notify(const std::function<void()>* notifier) {
    if (notifier && *notifier) (*notifier)();
  }
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_FLOW_DEPS_H_
