// Metrics: the daemon's Prometheus registry, a thin typed layer over
// prometheus-cpp (Debian's prometheus-cpp-dev: its core registry and
// TextSerializer; its web server is not used, /metrics is a route of ours).
//
// A Registry holds metric families by name. A family has a fixed list of
// label names; each distinct list of label values is one series, created on
// first use by WithLabels() and kept for the registry's lifetime, so callers
// may cache the returned pointer and update it with no lookup at all:
//
//   metrics::Registry registry;
//   auto& requests = registry.AddCounter("iom_http_requests_total",
//                                        "HTTP requests", {"route", "status"});
//   requests.WithLabels({"/v1/recall", "200"})->Inc();
//   registry.AddCallbackGauge("iom_db_size_bytes", "Database size",
//                             [&] { return store.SizeBytes(); });
//   std::string text = registry.Render();  // exposition format 0.0.4
//
// What this layer adds to prometheus-cpp: label values by position with a
// fixed arity, a counter that ignores negative deltas, gauges computed at
// scrape time (prometheus-cpp has none), strict re-registration, and a
// rendering sorted by family and series so scrapes diff cleanly.
//
// Label values must come from a bounded set (route patterns, status codes):
// every distinct value list is a series that lives as long as the registry.
//
// Registering a name twice returns the existing family when the type, label
// names (and, for histograms, buckets) match, so components may share one; a
// mismatch, an invalid name or a wrong number of label values is a
// programming error and throws std::invalid_argument.
//
// Ownership: the Registry owns every family and series; pointers and
// references it returns stay valid until it is destroyed. Callbacks are
// owned by the registry and must stay callable until RemoveCallback() or the
// registry's destruction. A Counter, Gauge or Histogram constructed on its
// own (tests, a component without a registry) owns its value.
//
// Thread-safety: everything is safe to call concurrently. Counter and gauge
// updates are atomics of prometheus-cpp; WithLabels() takes a shared lock on
// its family (an exclusive one only to create a series). Render() calls
// callbacks without holding the registry lock, so a callback may itself use
// the registry.
#ifndef IOM_SERVER_METRICS_METRICS_H_
#define IOM_SERVER_METRICS_METRICS_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace prometheus {
class Counter;
class Gauge;
class Histogram;
class Registry;
}  // namespace prometheus

namespace iom::metrics {

// Label values, in the order of the family's label names.
using LabelValues = std::vector<std::string>;

// A monotonically increasing value (requests served, bytes written).
class Counter {
 public:
  Counter();  // a counter of its own, in no registry
  explicit Counter(prometheus::Counter* series);  // a registry's series
  ~Counter();
  Counter(const Counter&) = delete;
  Counter& operator=(const Counter&) = delete;

  // Negative and NaN deltas are ignored: a counter never goes down.
  void Inc(double delta = 1.0);
  double Value() const;

 private:
  std::unique_ptr<prometheus::Counter> own_;
  prometheus::Counter* series_;
};

// A value that goes up and down (requests in flight, queue depth).
class Gauge {
 public:
  Gauge();  // a gauge of its own, in no registry
  explicit Gauge(prometheus::Gauge* series);  // a registry's series
  ~Gauge();
  Gauge(const Gauge&) = delete;
  Gauge& operator=(const Gauge&) = delete;

  void Set(double value);
  void Inc(double delta = 1.0);
  void Dec(double delta = 1.0) { Inc(-delta); }
  double Value() const;

 private:
  std::unique_ptr<prometheus::Gauge> own_;
  prometheus::Gauge* series_;
};

// Observations counted into fixed buckets (upper bounds, strictly
// increasing; +Inf is implicit).
class Histogram {
 public:
  struct Snapshot {
    std::vector<uint64_t> cumulative;  // one per bound, then +Inf
    uint64_t count = 0;                // == cumulative.back()
    double sum = 0;
  };

  // A histogram of its own, in no registry.
  explicit Histogram(std::shared_ptr<const std::vector<double>> bounds);
  // A registry's series.
  Histogram(std::shared_ptr<const std::vector<double>> bounds,
            prometheus::Histogram* series);
  ~Histogram();
  Histogram(const Histogram&) = delete;
  Histogram& operator=(const Histogram&) = delete;

  void Observe(double value);  // NaN is ignored
  // Self-consistent (prometheus-cpp observes and collects under one lock):
  // buckets are cumulative and count equals the +Inf bucket.
  Snapshot Snap() const;
  const std::vector<double>& bounds() const { return *bounds_; }

 private:
  std::shared_ptr<const std::vector<double>> bounds_;
  std::unique_ptr<prometheus::Histogram> own_;
  prometheus::Histogram* series_;
};

// What a family is: its name, type and label names. Internal to the
// registry, which keeps one per name to check re-registrations.
class FamilyBase {
 public:
  enum class Type { kCounter, kGauge, kHistogram };
  FamilyBase(std::string name, std::string help, Type type,
             std::vector<std::string> label_names);
  virtual ~FamilyBase() = default;
  FamilyBase(const FamilyBase&) = delete;
  FamilyBase& operator=(const FamilyBase&) = delete;

  const std::string& name() const { return name_; }
  const std::string& help() const { return help_; }  // escaped
  Type type() const { return type_; }
  const std::vector<std::string>& label_names() const { return label_names_; }

 protected:
  // Throws std::invalid_argument unless values has one entry per label name.
  void CheckArity(const LabelValues& values) const;

 private:
  std::string name_;
  std::string help_;
  Type type_;
  std::vector<std::string> label_names_;
};

// One named metric and its series, by label values.
template <typename M>
class Family final : public FamilyBase {
 public:
  // Makes the series of a list of label values (in the prometheus-cpp
  // family the registry made for this one).
  using Factory = std::function<std::unique_ptr<M>(const LabelValues&)>;
  Family(std::string name, std::string help, Type type,
         std::vector<std::string> label_names, Factory factory)
      : FamilyBase(std::move(name), std::move(help), type,
                   std::move(label_names)),
        factory_(std::move(factory)) {
    if (this->label_names().empty()) WithLabels({});
  }

  // The series for these label values, created on first use. Never null.
  M* WithLabels(const LabelValues& values) {
    {
      std::shared_lock lock(mu_);
      auto it = series_.find(values);
      if (it != series_.end()) return it->second.get();
    }
    CheckArity(values);
    std::unique_lock lock(mu_);
    auto& slot = series_[values];
    if (!slot) slot = factory_(values);
    return slot.get();
  }

 private:
  Factory factory_;
  mutable std::shared_mutex mu_;
  std::map<LabelValues, std::unique_ptr<M>> series_;
};

// One sample of a callback family.
struct LabeledValue {
  LabelValues labels;
  double value = 0;
};

class Registry {
 public:
  Registry();
  ~Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  Family<Counter>& AddCounter(const std::string& name, const std::string& help,
                              std::vector<std::string> label_names = {});
  Family<Gauge>& AddGauge(const std::string& name, const std::string& help,
                          std::vector<std::string> label_names = {});
  Family<Histogram>& AddHistogram(const std::string& name,
                                  const std::string& help,
                                  std::vector<std::string> label_names,
                                  std::vector<double> bounds);

  // A gauge computed at scrape time (database size, job queue depth). The
  // callback runs on the thread calling Render() and must be cheap. A
  // callback returning NaN is rendered as NaN.
  void AddCallbackGauge(const std::string& name, const std::string& help,
                        std::function<double()> fn);
  // The same with labels: the callback returns every series.
  void AddCallbackGaugeFamily(const std::string& name, const std::string& help,
                              std::vector<std::string> label_names,
                              std::function<std::vector<LabeledValue>()> fn);
  // Removes a callback family (before what it reads is destroyed). Returns
  // false if there is no callback family of that name.
  bool RemoveCallback(const std::string& name);

  // Every family, sorted by name, in text exposition format 0.0.4.
  std::string Render() const;

  // 1 ms .. 10 s, for request latencies in seconds.
  static std::vector<double> DefaultLatencyBuckets();
  // start, start*factor, ... (count bounds).
  static std::vector<double> ExponentialBuckets(double start, double factor,
                                                int count);

 private:
  struct Callback {
    std::string help;
    std::vector<std::string> label_names;
    std::shared_ptr<std::function<std::vector<LabeledValue>()>> fn;
  };
  // Returns the family `name` if compatible, else registers make().
  FamilyBase& GetOrAdd(const std::string& name, FamilyBase::Type type,
                       const std::vector<std::string>& label_names,
                       const std::function<bool()>& same,
                       const std::function<std::shared_ptr<FamilyBase>()>& make);

  std::shared_ptr<prometheus::Registry> registry_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<FamilyBase>> families_;
  std::map<std::string, Callback> callbacks_;
  std::map<std::string, std::vector<double>> histogram_bounds_;
};

// Rendering helpers, exposed for tests and for families defined elsewhere.
// Formats a sample value: integers without exponent, +Inf/-Inf/NaN.
std::string FormatValue(double value);
// Escapes a label value (\\, \", \n).
std::string EscapeLabelValue(std::string_view value);
// Appends `name{l1="v1",...,extra_name="extra_value"} value\n` to *out;
// extra_name empty means no extra label.
void AppendSample(std::string* out, std::string_view name,
                  const std::vector<std::string>& label_names,
                  const LabelValues& label_values, std::string_view extra_name,
                  std::string_view extra_value, double value);

}  // namespace iom::metrics

#endif  // IOM_SERVER_METRICS_METRICS_H_
