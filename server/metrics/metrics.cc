#include "server/metrics/metrics.h"

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/metric_family.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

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

// prometheus-cpp's labels are a map by name; ours are values by position.
prometheus::Labels ToLabels(const std::vector<std::string>& names,
                            const LabelValues& values) {
  prometheus::Labels labels;
  for (size_t i = 0; i < names.size(); ++i) labels[names[i]] = values[i];
  return labels;
}

// prometheus-cpp 1.0.1's TextSerializer writes HELP as given (the format
// wants '\\' and '\n' escaped there), so the registry hands it escaped.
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

// Labels in the family's declared order (prometheus-cpp sorts them by
// name), as the series were always written: `{route,method,status}`.
void OrderLabels(const std::vector<std::string>& names,
                 prometheus::MetricFamily* family) {
  for (prometheus::ClientMetric& metric : family->metric) {
    std::vector<prometheus::ClientMetric::Label> ordered;
    for (const std::string& name : names) {
      for (const auto& label : metric.label) {
        if (label.name == name) ordered.push_back(label);
      }
    }
    if (ordered.size() == metric.label.size()) metric.label = ordered;
  }
}

// A scrape in a stable order: families by name, series by label values
// (prometheus-cpp keeps series in a hash map).
void SortForRendering(std::vector<prometheus::MetricFamily>* families) {
  auto values = [](const prometheus::ClientMetric& m) {
    std::vector<std::string> v;
    for (const auto& label : m.label) v.push_back(label.value);
    return v;
  };
  for (auto& family : *families) {
    std::stable_sort(family.metric.begin(), family.metric.end(),
                     [&](const prometheus::ClientMetric& a,
                         const prometheus::ClientMetric& b) {
                       return values(a) < values(b);
                     });
  }
  std::sort(families->begin(), families->end(),
            [](const prometheus::MetricFamily& a,
               const prometheus::MetricFamily& b) { return a.name < b.name; });
}

prometheus::MetricType PrometheusType(FamilyBase::Type type) {
  switch (type) {
    case FamilyBase::Type::kCounter:
      return prometheus::MetricType::Counter;
    case FamilyBase::Type::kGauge:
      return prometheus::MetricType::Gauge;
    case FamilyBase::Type::kHistogram:
      return prometheus::MetricType::Histogram;
  }
  return prometheus::MetricType::Untyped;
}

}  // namespace

Counter::Counter()
    : own_(std::make_unique<prometheus::Counter>()), series_(own_.get()) {}
Counter::Counter(prometheus::Counter* series) : series_(series) {}
Counter::~Counter() = default;

void Counter::Inc(double delta) {
  if (!(delta >= 0)) return;  // also rejects NaN
  series_->Increment(delta);
}

double Counter::Value() const { return series_->Value(); }

Gauge::Gauge()
    : own_(std::make_unique<prometheus::Gauge>()), series_(own_.get()) {}
Gauge::Gauge(prometheus::Gauge* series) : series_(series) {}
Gauge::~Gauge() = default;

void Gauge::Set(double value) { series_->Set(value); }
void Gauge::Inc(double delta) { series_->Increment(delta); }
double Gauge::Value() const { return series_->Value(); }

Histogram::Histogram(std::shared_ptr<const std::vector<double>> bounds)
    : bounds_(std::move(bounds)),
      own_(std::make_unique<prometheus::Histogram>(*bounds_)),
      series_(own_.get()) {}
Histogram::Histogram(std::shared_ptr<const std::vector<double>> bounds,
                     prometheus::Histogram* series)
    : bounds_(std::move(bounds)), series_(series) {}
Histogram::~Histogram() = default;

void Histogram::Observe(double value) {
  if (std::isnan(value)) return;
  series_->Observe(value);
}

Histogram::Snapshot Histogram::Snap() const {
  const prometheus::ClientMetric::Histogram h = series_->Collect().histogram;
  Snapshot snap;
  for (const auto& bucket : h.bucket) {
    snap.cumulative.push_back(bucket.cumulative_count);
  }
  snap.count = h.sample_count;
  snap.sum = h.sample_sum;
  return snap;
}

FamilyBase::FamilyBase(std::string name, std::string help, Type type,
                       std::vector<std::string> label_names)
    : name_(std::move(name)),
      help_(std::move(help)),
      type_(type),
      label_names_(std::move(label_names)) {}

void FamilyBase::CheckArity(const LabelValues& values) const {
  if (values.size() != label_names_.size()) {
    throw std::invalid_argument(
        "metrics: " + name_ + " takes " + std::to_string(label_names_.size()) +
        " label values, got " + std::to_string(values.size()));
  }
}

Registry::Registry() : registry_(std::make_shared<prometheus::Registry>()) {}
Registry::~Registry() = default;

FamilyBase& Registry::GetOrAdd(
    const std::string& name, FamilyBase::Type type,
    const std::vector<std::string>& label_names,
    const std::function<bool()>& same,
    const std::function<std::shared_ptr<FamilyBase>()>& make) {
  CheckNames(name, label_names);
  std::lock_guard lock(mu_);
  if (callbacks_.count(name)) {
    throw std::invalid_argument("metrics: " + name +
                                " is already a callback gauge");
  }
  auto it = families_.find(name);
  if (it != families_.end()) {
    const FamilyBase& existing = *it->second;
    if (existing.type() != type || existing.label_names() != label_names ||
        !same()) {
      throw std::invalid_argument("metrics: " + name +
                                  " registered twice with different shapes");
    }
    return *it->second;
  }
  return *families_.emplace(name, make()).first->second;
}

Family<Counter>& Registry::AddCounter(const std::string& name,
                                      const std::string& help,
                                      std::vector<std::string> label_names) {
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    auto& family = prometheus::BuildCounter()
                       .Name(name)
                       .Help(EscapeHelp(help))
                       .Register(*registry_);
    return std::make_shared<Family<Counter>>(
        name, EscapeHelp(help), FamilyBase::Type::kCounter, label_names,
        [&family, label_names](const LabelValues& values) {
          return std::make_unique<Counter>(
              &family.Add(ToLabels(label_names, values)));
        });
  };
  return static_cast<Family<Counter>&>(GetOrAdd(
      name, FamilyBase::Type::kCounter, label_names, [] { return true; },
      make));
}

Family<Gauge>& Registry::AddGauge(const std::string& name,
                                  const std::string& help,
                                  std::vector<std::string> label_names) {
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    auto& family = prometheus::BuildGauge()
                       .Name(name)
                       .Help(EscapeHelp(help))
                       .Register(*registry_);
    return std::make_shared<Family<Gauge>>(
        name, EscapeHelp(help), FamilyBase::Type::kGauge, label_names,
        [&family, label_names](const LabelValues& values) {
          return std::make_unique<Gauge>(
              &family.Add(ToLabels(label_names, values)));
        });
  };
  return static_cast<Family<Gauge>&>(GetOrAdd(
      name, FamilyBase::Type::kGauge, label_names, [] { return true; }, make));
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
  // Runs under mu_, like `same`: the bounds are recorded with the family.
  auto make = [&]() -> std::shared_ptr<FamilyBase> {
    histogram_bounds_[name] = *shared;
    auto& family = prometheus::BuildHistogram()
                       .Name(name)
                       .Help(EscapeHelp(help))
                       .Register(*registry_);
    return std::make_shared<Family<Histogram>>(
        name, EscapeHelp(help), FamilyBase::Type::kHistogram, label_names,
        [&family, label_names, shared](const LabelValues& values) {
          return std::make_unique<Histogram>(
              shared, &family.Add(ToLabels(label_names, values), *shared));
        });
  };
  // Same buckets, else two components would silently disagree.
  auto same = [&] { return histogram_bounds_[name] == *shared; };
  return static_cast<Family<Histogram>&>(GetOrAdd(
      name, FamilyBase::Type::kHistogram, label_names, same, make));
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
  CheckNames(name, label_names);
  std::lock_guard lock(mu_);
  if (families_.count(name) || callbacks_.count(name)) {
    throw std::invalid_argument("metrics: " + name +
                                " registered twice with different shapes");
  }
  callbacks_[name] = Callback{
      EscapeHelp(help), std::move(label_names),
      std::make_shared<std::function<std::vector<LabeledValue>()>>(
          std::move(fn))};
}

bool Registry::RemoveCallback(const std::string& name) {
  std::lock_guard lock(mu_);
  return callbacks_.erase(name) > 0;
}

std::string Registry::Render() const {
  std::map<std::string, Callback> callbacks;
  std::map<std::string, std::shared_ptr<FamilyBase>> ours;
  {
    std::lock_guard lock(mu_);
    callbacks = callbacks_;
    ours = families_;
  }
  std::vector<prometheus::MetricFamily> families = registry_->Collect();
  for (auto& family : families) {
    auto it = ours.find(family.name);
    if (it == ours.end()) continue;
    OrderLabels(it->second->label_names(), &family);
    ours.erase(it);
  }
  // prometheus-cpp leaves out a family with no series yet; its HELP and
  // TYPE lines were always there (a labelled family before first use).
  for (const auto& [name, family] : ours) {
    families.push_back({name, family->help(), PrometheusType(family->type()),
                        {}});
  }
  for (const auto& [name, callback] : callbacks) {
    prometheus::MetricFamily family{name, callback.help,
                                    prometheus::MetricType::Gauge, {}};
    for (const LabeledValue& sample : (*callback.fn)()) {
      // A callback returning the wrong arity is skipped, not rendered
      // broken: one bad series must not spoil the whole scrape.
      if (sample.labels.size() != callback.label_names.size()) continue;
      prometheus::ClientMetric metric;
      for (size_t i = 0; i < sample.labels.size(); ++i) {
        metric.label.push_back({callback.label_names[i], sample.labels[i]});
      }
      metric.gauge.value = sample.value;
      family.metric.push_back(std::move(metric));
    }
    families.push_back(std::move(family));
  }
  SortForRendering(&families);
  return prometheus::TextSerializer().Serialize(families);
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
