#include "server/metrics/metrics.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace iom::metrics {
namespace {

bool IsNameStart(char c, bool allow_colon) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
         (allow_colon && c == ':');
}

bool IsValidName(std::string_view name, bool allow_colon) {
  if (name.empty() || !IsNameStart(name[0], allow_colon)) return false;
  return std::all_of(name.begin(), name.end(), [&](char c) {
    return IsNameStart(c, allow_colon) || (c >= '0' && c <= '9');
  });
}

void CheckNames(const std::string& name,
                const std::vector<std::string>& label_names) {
  if (!IsValidName(name, /*allow_colon=*/true)) {
    throw std::invalid_argument("metrics: invalid metric name '" + name + "'");
  }
  for (const auto& label : label_names) {
    // "le" is reserved for histogram buckets, "__" for Prometheus itself.
    if (!IsValidName(label, false) || label.rfind("__", 0) == 0 ||
        label == "le") {
      throw std::invalid_argument("metrics: invalid label name '" + label +
                                  "' on " + name);
    }
  }
}

std::string EscapeHelp(std::string_view help) {
  std::string out;
  for (char c : help) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string_view TypeName(FamilyBase::Type type) {
  switch (type) {
    case FamilyBase::Type::kCounter:
      return "counter";
    case FamilyBase::Type::kGauge:
      return "gauge";
    case FamilyBase::Type::kHistogram:
      return "histogram";
  }
  return "untyped";
}

void AtomicAdd(std::atomic<double>& target, double delta) {
  target.fetch_add(delta, std::memory_order_relaxed);
}

// A gauge family whose series come from a callback at scrape time.
class CallbackFamily final : public FamilyBase {
 public:
  CallbackFamily(std::string name, std::string help,
                 std::vector<std::string> label_names,
                 std::function<std::vector<LabeledValue>()> fn)
      : FamilyBase(std::move(name), std::move(help), Type::kGauge,
                   std::move(label_names)),
        fn_(std::move(fn)) {}

 protected:
  void RenderSeries(std::string* out) const override {
    for (const auto& sample : fn_()) {
      // A callback returning the wrong arity is skipped, not rendered
      // broken: one bad series must not spoil the whole scrape.
      if (sample.labels.size() != label_names().size()) continue;
      AppendSample(out, name(), label_names(), sample.labels, "", "",
                   sample.value);
    }
  }

 private:
  std::function<std::vector<LabeledValue>()> fn_;
};

}  // namespace

void Counter::Inc(double delta) {
  if (!(delta >= 0)) return;  // also rejects NaN
  AtomicAdd(value_, delta);
}

void Gauge::Inc(double delta) { AtomicAdd(value_, delta); }

Histogram::Histogram(std::shared_ptr<const std::vector<double>> bounds)
    : bounds_(std::move(bounds)),
      buckets_(new std::atomic<uint64_t>[bounds_->size() + 1]) {
  for (size_t i = 0; i <= bounds_->size(); ++i) buckets_[i] = 0;
}

void Histogram::Observe(double value) {
  if (std::isnan(value)) return;
  // Buckets are "less than or equal": the first bound >= value.
  const auto& b = *bounds_;
  size_t i = std::lower_bound(b.begin(), b.end(), value) - b.begin();
  buckets_[i].fetch_add(1, std::memory_order_relaxed);
  AtomicAdd(sum_, value);
}

Histogram::Snapshot Histogram::Snap() const {
  Snapshot snap;
  snap.cumulative.resize(bounds_->size() + 1);
  uint64_t running = 0;
  for (size_t i = 0; i <= bounds_->size(); ++i) {
    running += buckets_[i].load(std::memory_order_relaxed);
    snap.cumulative[i] = running;
  }
  snap.count = running;
  snap.sum = sum_.load(std::memory_order_relaxed);
  return snap;
}

FamilyBase::FamilyBase(std::string name, std::string help, Type type,
                       std::vector<std::string> label_names)
    : name_(std::move(name)),
      help_(std::move(help)),
      type_(type),
      label_names_(std::move(label_names)) {}

void FamilyBase::Render(std::string* out) const {
  *out += "# HELP " + name_ + " " + EscapeHelp(help_) + "\n";
  *out += "# TYPE " + name_ + " ";
  *out += TypeName(type_);
  *out += "\n";
  RenderSeries(out);
}

void FamilyBase::CheckArity(const LabelValues& values) const {
  if (values.size() != label_names_.size()) {
    throw std::invalid_argument(
        "metrics: " + name_ + " takes " + std::to_string(label_names_.size()) +
        " label values, got " + std::to_string(values.size()));
  }
}

template <>
void Family<Counter>::RenderSeries(std::string* out) const {
  std::shared_lock lock(mu_);
  for (const auto& [labels, counter] : series_) {
    AppendSample(out, name(), label_names(), labels, "", "", counter->Value());
  }
}

template <>
void Family<Gauge>::RenderSeries(std::string* out) const {
  std::shared_lock lock(mu_);
  for (const auto& [labels, gauge] : series_) {
    AppendSample(out, name(), label_names(), labels, "", "", gauge->Value());
  }
}

template <>
void Family<Histogram>::RenderSeries(std::string* out) const {
  std::shared_lock lock(mu_);
  for (const auto& [labels, histogram] : series_) {
    const Histogram::Snapshot snap = histogram->Snap();
    const auto& bounds = histogram->bounds();
    const std::string bucket = name() + "_bucket";
    for (size_t i = 0; i < bounds.size(); ++i) {
      AppendSample(out, bucket, label_names(), labels, "le",
                   FormatValue(bounds[i]), double(snap.cumulative[i]));
    }
    AppendSample(out, bucket, label_names(), labels, "le", "+Inf",
                 double(snap.count));
    AppendSample(out, name() + "_sum", label_names(), labels, "", "", snap.sum);
    AppendSample(out, name() + "_count", label_names(), labels, "", "",
                 double(snap.count));
  }
}

FamilyBase& Registry::GetOrAdd(
    const std::string& name, FamilyBase::Type type,
    const std::vector<std::string>& label_names,
    const std::function<bool(const FamilyBase&)>& same,
    const std::function<std::shared_ptr<FamilyBase>()>& make, bool callback) {
  CheckNames(name, label_names);
  std::lock_guard lock(mu_);
  auto it = families_.find(name);
  if (it != families_.end()) {
    const FamilyBase& existing = *it->second;
    if (callback || is_callback_.at(name) || existing.type() != type ||
        existing.label_names() != label_names || !same(existing)) {
      throw std::invalid_argument("metrics: " + name +
                                  " registered twice with different shapes");
    }
    return *it->second;
  }
  auto family = make();
  is_callback_[name] = callback;
  return *families_.emplace(name, std::move(family)).first->second;
}

Family<Counter>& Registry::AddCounter(const std::string& name,
                                      const std::string& help,
                                      std::vector<std::string> label_names) {
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    return std::make_shared<Family<Counter>>(
        name, help, FamilyBase::Type::kCounter, label_names,
        [] { return std::make_unique<Counter>(); });
  };
  return static_cast<Family<Counter>&>(GetOrAdd(
      name, FamilyBase::Type::kCounter, label_names,
      [](const FamilyBase&) { return true; }, make, false));
}

Family<Gauge>& Registry::AddGauge(const std::string& name,
                                  const std::string& help,
                                  std::vector<std::string> label_names) {
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    return std::make_shared<Family<Gauge>>(
        name, help, FamilyBase::Type::kGauge, label_names,
        [] { return std::make_unique<Gauge>(); });
  };
  return static_cast<Family<Gauge>&>(GetOrAdd(
      name, FamilyBase::Type::kGauge, label_names,
      [](const FamilyBase&) { return true; }, make, false));
}

Family<Histogram>& Registry::AddHistogram(const std::string& name,
                                          const std::string& help,
                                          std::vector<std::string> label_names,
                                          std::vector<double> bounds) {
  for (size_t i = 0; i < bounds.size(); ++i) {
    if (!std::isfinite(bounds[i]) || (i > 0 && bounds[i] <= bounds[i - 1])) {
      throw std::invalid_argument("metrics: " + name +
                                  " buckets must be finite and increasing");
    }
  }
  auto shared = std::make_shared<const std::vector<double>>(std::move(bounds));
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    return std::make_shared<Family<Histogram>>(
        name, help, FamilyBase::Type::kHistogram, label_names,
        [shared] { return std::make_unique<Histogram>(shared); });
  };
  // Same buckets, else two components would silently disagree. Runs under
  // mu_, like make().
  auto same = [&](const FamilyBase&) {
    return histogram_bounds_[name] == *shared;
  };
  auto make_and_record = [&]() {
    histogram_bounds_[name] = *shared;
    return make();
  };
  return static_cast<Family<Histogram>&>(
      GetOrAdd(name, FamilyBase::Type::kHistogram, label_names, same,
               make_and_record, false));
}

void Registry::AddCallbackGauge(const std::string& name,
                                const std::string& help,
                                std::function<double()> fn) {
  AddCallbackGaugeFamily(name, help, {},
                         [fn = std::move(fn)]() -> std::vector<LabeledValue> {
                           return {LabeledValue{{}, fn()}};
                         });
}

void Registry::AddCallbackGaugeFamily(
    const std::string& name, const std::string& help,
    std::vector<std::string> label_names,
    std::function<std::vector<LabeledValue>()> fn) {
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    return std::make_shared<CallbackFamily>(name, help, label_names,
                                            std::move(fn));
  };
  GetOrAdd(
      name, FamilyBase::Type::kGauge, label_names,
      [](const FamilyBase&) { return false; }, make, true);
}

bool Registry::RemoveCallback(const std::string& name) {
  std::lock_guard lock(mu_);
  auto it = is_callback_.find(name);
  if (it == is_callback_.end() || !it->second) return false;
  is_callback_.erase(it);
  families_.erase(name);
  return true;
}

std::string Registry::Render() const {
  std::vector<std::shared_ptr<FamilyBase>> families;
  {
    std::lock_guard lock(mu_);
    families.reserve(families_.size());
    for (const auto& [name, family] : families_) families.push_back(family);
  }
  std::string out;
  for (const auto& family : families) family->Render(&out);
  return out;
}

std::vector<double> Registry::DefaultLatencyBuckets() {
  return {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
          0.25,  0.5,    1,     2.5,  5,     10};
}

std::vector<double> Registry::ExponentialBuckets(double start, double factor,
                                                 int count) {
  std::vector<double> bounds;
  for (int i = 0; i < count; ++i, start *= factor) bounds.push_back(start);
  return bounds;
}

std::string FormatValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    return std::to_string(static_cast<int64_t>(value));
  }
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, end);
}

std::string EscapeLabelValue(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void AppendSample(std::string* out, std::string_view name,
                  const std::vector<std::string>& label_names,
                  const LabelValues& label_values, std::string_view extra_name,
                  std::string_view extra_value, double value) {
  *out += name;
  if (!label_names.empty() || !extra_name.empty()) {
    *out += '{';
    bool first = true;
    auto add = [&](std::string_view key, std::string_view val) {
      if (!first) *out += ',';
      first = false;
      *out += key;
      *out += "=\"";
      *out += EscapeLabelValue(val);
      *out += '"';
    };
    for (size_t i = 0; i < label_names.size(); ++i) {
      add(label_names[i], label_values[i]);
    }
    if (!extra_name.empty()) add(extra_name, extra_value);
    *out += '}';
  }
  *out += ' ';
  *out += FormatValue(value);
  *out += '\n';
}

}  // namespace iom::metrics
