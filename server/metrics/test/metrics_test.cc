#include "server/metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace iom::metrics {
namespace {

// A strict reader of the text exposition format 0.0.4, enough to check that
// Render() output parses back to what was recorded.
struct Sample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value = 0;
};
struct Parsed {
  std::map<std::string, std::string> help, type;
  std::vector<Sample> samples;

  double Get(const std::string& name,
             const std::map<std::string, std::string>& labels) const {
    for (const auto& s : samples) {
      if (s.name == name && s.labels == labels) return s.value;
    }
    ADD_FAILURE() << "no sample " << name;
    return NAN;
  }
};

std::string Unescape(const std::string& in, size_t* pos) {
  std::string out;
  while (*pos < in.size() && in[*pos] != '"') {
    char c = in[(*pos)++];
    if (c == '\\') {
      char e = in.at((*pos)++);
      EXPECT_TRUE(e == '\\' || e == '"' || e == 'n') << "bad escape " << e;
      out += e == 'n' ? '\n' : e;
    } else {
      EXPECT_NE(c, '\n');
      out += c;
    }
  }
  EXPECT_LT(*pos, in.size()) << "unterminated label value";
  ++*pos;  // closing quote
  return out;
}

Sample ParseSample(const std::string& line) {
  Sample s;
  size_t pos = line.find_first_of("{ ");
  s.name = line.substr(0, pos);
  if (line[pos] == '{') {
    ++pos;
    while (line[pos] != '}') {
      size_t eq = line.find("=\"", pos);
      EXPECT_NE(eq, std::string::npos) << line;
      std::string key = line.substr(pos, eq - pos);
      pos = eq + 2;
      std::string value = Unescape(line, &pos);
      EXPECT_TRUE(s.labels.emplace(key, value).second) << "dup label " << key;
      if (line[pos] == ',') ++pos;
    }
    ++pos;
  }
  EXPECT_EQ(line[pos], ' ') << line;
  std::string v = line.substr(pos + 1);
  if (v == "+Inf") {
    s.value = INFINITY;
  } else if (v == "-Inf") {
    s.value = -INFINITY;
  } else if (v == "NaN") {
    s.value = NAN;
  } else {
    size_t used = 0;
    s.value = std::stod(v, &used);
    EXPECT_EQ(used, v.size()) << line;
  }
  return s;
}

std::string FamilyOf(const std::string& sample, const Parsed& p) {
  if (p.type.count(sample)) return sample;
  for (const char* suffix : {"_bucket", "_sum", "_count"}) {
    std::string s(suffix);
    if (sample.size() > s.size() &&
        sample.compare(sample.size() - s.size(), s.size(), s) == 0) {
      std::string base = sample.substr(0, sample.size() - s.size());
      if (p.type.count(base) && p.type.at(base) == "histogram") return base;
    }
  }
  return "";
}

Parsed Parse(const std::string& text) {
  Parsed p;
  EXPECT_TRUE(text.empty() || text.back() == '\n');
  std::istringstream in(text);
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.rfind("# HELP ", 0) == 0) {
      std::string rest = line.substr(7);
      current = rest.substr(0, rest.find(' '));
      EXPECT_TRUE(
          p.help.emplace(current, rest.substr(current.size() + 1)).second)
          << "family twice: " << current;
    } else if (line.rfind("# TYPE ", 0) == 0) {
      std::string rest = line.substr(7);
      std::string name = rest.substr(0, rest.find(' '));
      EXPECT_EQ(name, current) << "TYPE must follow its HELP";
      p.type[name] = rest.substr(name.size() + 1);
    } else {
      Sample s = ParseSample(line);
      EXPECT_EQ(FamilyOf(s.name, p), current) << "sample outside its family";
      p.samples.push_back(s);
    }
  }
  return p;
}

TEST(MetricsTest, CountersAndGaugesRenderAndParseBack) {
  Registry r;
  auto& c = r.AddCounter("iom_test_total", "A test counter", {"route", "code"});
  c.WithLabels({"/v1/recall", "200"})->Inc();
  c.WithLabels({"/v1/recall", "200"})->Inc(2);
  c.WithLabels({"/v1/x", "500"})->Inc(0.5);
  c.WithLabels({"/v1/x", "500"})->Inc(-3);  // ignored
  auto& g = r.AddGauge("iom_test_gauge", "A gauge");
  g.WithLabels({})->Set(7);
  g.WithLabels({})->Dec(2);

  Parsed p = Parse(r.Render());
  EXPECT_EQ(p.type.at("iom_test_total"), "counter");
  EXPECT_EQ(p.type.at("iom_test_gauge"), "gauge");
  EXPECT_EQ(p.help.at("iom_test_total"), "A test counter");
  EXPECT_EQ(p.Get("iom_test_total", {{"route", "/v1/recall"}, {"code", "200"}}),
            3);
  EXPECT_EQ(p.Get("iom_test_total", {{"route", "/v1/x"}, {"code", "500"}}),
            0.5);
  EXPECT_EQ(p.Get("iom_test_gauge", {}), 5);
}

TEST(MetricsTest, UnlabeledFamiliesRenderZeroBeforeFirstUse) {
  Registry r;
  r.AddCounter("iom_a_total", "a");
  EXPECT_NE(r.Render().find("\niom_a_total 0\n"), std::string::npos);
}

TEST(MetricsTest, LabelValuesAndHelpAreEscaped) {
  Registry r;
  r.AddCounter("iom_esc_total", "line one\nback\\slash", {"v"})
      .WithLabels({"a\"b\\c\nd"})
      ->Inc();
  std::string text = r.Render();
  EXPECT_NE(text.find("# HELP iom_esc_total line one\\nback\\\\slash\n"),
            std::string::npos);
  EXPECT_NE(text.find(R"(iom_esc_total{v="a\"b\\c\nd"} 1)"), std::string::npos);
  Parsed p = Parse(text);
  EXPECT_EQ(p.Get("iom_esc_total", {{"v", "a\"b\\c\nd"}}), 1);
}

TEST(MetricsTest, HistogramBucketsAreCumulativeWithSumAndCount) {
  Registry r;
  auto& h =
      r.AddHistogram("iom_lat_seconds", "latency", {"route"}, {0.01, 0.1, 1});
  auto* s = h.WithLabels({"/r"});
  for (double v : {0.005, 0.01, 0.05, 0.5, 2.0}) s->Observe(v);
  Parsed p = Parse(r.Render());
  EXPECT_EQ(p.type.at("iom_lat_seconds"), "histogram");
  auto bucket = [&](const std::string& le) {
    return p.Get("iom_lat_seconds_bucket", {{"route", "/r"}, {"le", le}});
  };
  EXPECT_EQ(bucket("0.01"), 2);  // 0.01 counts as "<= 0.01"
  EXPECT_EQ(bucket("0.1"), 3);
  EXPECT_EQ(bucket("1"), 4);
  EXPECT_EQ(bucket("+Inf"), 5);
  EXPECT_EQ(p.Get("iom_lat_seconds_count", {{"route", "/r"}}), 5);
  EXPECT_NEAR(p.Get("iom_lat_seconds_sum", {{"route", "/r"}}), 2.565, 1e-9);
}

TEST(MetricsTest, CallbackGaugesAreComputedAtScrapeTime) {
  Registry r;
  double size = 10;
  r.AddCallbackGauge("iom_db_size_bytes", "db size", [&] { return size; });
  r.AddCallbackGaugeFamily("iom_jobs", "jobs by state", {"state"}, [] {
    return std::vector<LabeledValue>{{{"queued"}, 3}, {{"running"}, 1}};
  });
  EXPECT_EQ(Parse(r.Render()).Get("iom_db_size_bytes", {}), 10);
  size = 1.5e20;
  Parsed p = Parse(r.Render());
  EXPECT_EQ(p.Get("iom_db_size_bytes", {}), 1.5e20);
  EXPECT_EQ(p.Get("iom_jobs", {{"state", "queued"}}), 3);
  EXPECT_TRUE(r.RemoveCallback("iom_db_size_bytes"));
  EXPECT_FALSE(r.RemoveCallback("iom_db_size_bytes"));
  EXPECT_EQ(r.Render().find("iom_db_size_bytes"), std::string::npos);
}

TEST(MetricsTest, SpecialValuesFormat) {
  EXPECT_EQ(FormatValue(3), "3");
  EXPECT_EQ(FormatValue(-2), "-2");
  EXPECT_EQ(FormatValue(0.25), "0.25");
  EXPECT_EQ(FormatValue(INFINITY), "+Inf");
  EXPECT_EQ(FormatValue(-INFINITY), "-Inf");
  EXPECT_EQ(FormatValue(NAN), "NaN");
  EXPECT_EQ(std::stod(FormatValue(1e300)), 1e300);
}

TEST(MetricsTest, ReRegistrationSharesCompatibleFamiliesAndRejectsOthers) {
  Registry r;
  auto& a = r.AddCounter("iom_same_total", "x", {"l"});
  auto& b = r.AddCounter("iom_same_total", "x", {"l"});
  EXPECT_EQ(&a, &b);
  EXPECT_THROW(r.AddGauge("iom_same_total", "x", {"l"}), std::invalid_argument);
  EXPECT_THROW(r.AddCounter("iom_same_total", "x", {"m"}),
               std::invalid_argument);
  r.AddHistogram("iom_h", "h", {}, {1, 2});
  EXPECT_NO_THROW(r.AddHistogram("iom_h", "h", {}, {1, 2}));
  EXPECT_THROW(r.AddHistogram("iom_h", "h", {}, {1, 3}), std::invalid_argument);
}

TEST(MetricsTest, InvalidNamesAndArityThrow) {
  Registry r;
  EXPECT_THROW(r.AddCounter("1bad", "x"), std::invalid_argument);
  EXPECT_THROW(r.AddCounter("bad-name", "x"), std::invalid_argument);
  EXPECT_THROW(r.AddCounter("ok", "x", {"le"}), std::invalid_argument);
  EXPECT_THROW(r.AddCounter("ok2", "x", {"__x"}), std::invalid_argument);
  EXPECT_THROW(r.AddHistogram("h", "x", {}, {2, 1}), std::invalid_argument);
  auto& c = r.AddCounter("ok3", "x", {"a", "b"});
  EXPECT_THROW(c.WithLabels({"only-one"}), std::invalid_argument);
}

TEST(MetricsTest, ConcurrentUpdatesAreExact) {
  Registry r;
  auto& c = r.AddCounter("iom_conc_total", "x", {"t"});
  auto& h = r.AddHistogram("iom_conc_seconds", "x", {}, {0.5});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10000; ++i) {
        c.WithLabels({std::to_string(i % 3)})->Inc();
        h.WithLabels({})->Observe(t % 2 ? 0.1 : 1.0);
        if (i % 1000 == 0) (void)r.Render();
      }
    });
  }
  for (auto& t : threads) t.join();
  Parsed p = Parse(r.Render());
  double total = 0;
  for (const char* k : {"0", "1", "2"})
    total += p.Get("iom_conc_total", {{"t", k}});
  EXPECT_EQ(total, 40000);
  EXPECT_EQ(p.Get("iom_conc_seconds_count", {}), 40000);
  EXPECT_EQ(p.Get("iom_conc_seconds_bucket", {{"le", "0.5"}}), 20000);
}

}  // namespace
}  // namespace iom::metrics
