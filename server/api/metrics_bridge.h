// MetricsBridge: publishes the memory's counters and the store's gauges in
// the Prometheus registry. The service keeps plain atomics (it knows no
// metrics library); Sync() copies their growth into counters at scrape time.
//
// Thread-safety: Sync() may be called concurrently (serialised inside).
#ifndef IOM_SERVER_API_METRICS_BRIDGE_H_
#define IOM_SERVER_API_METRICS_BRIDGE_H_

#include <mutex>
#include <utility>
#include <vector>

#include "server/memory/memory_service.h"
#include "server/metrics/metrics.h"
#include "server/store/store.h"

namespace iom::api {

class MetricsBridge {
 public:
  // All pointers are borrowed and must outlive the bridge.
  MetricsBridge(metrics::Registry* registry, store::Store* store,
                memory::MemoryService* memory);
  void Sync();

 private:
  std::mutex mu_;
  std::vector<std::pair<const std::atomic<int64_t>*, metrics::Counter*>>
      counters_;
};

}  // namespace iom::api

#endif  // IOM_SERVER_API_METRICS_BRIDGE_H_
