// The names, types and label sets of a real iomd's /metrics, compared with
// server/metrics/test/metrics_names.golden: the list taken from the daemon's
// output before the registry moved onto prometheus-cpp (plus the recognition
// index gauges added since). Dashboards and alerts select by these; a rename
// or a lost label breaks them silently.
//
// Set IOM_WRITE_METRICS_GOLDEN=<path> to write the list a daemon renders now
// (how the golden file was made), instead of comparing.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "tests/support/daemon_process.h"

namespace iom::metrics {
namespace {

// "name type" and then one "  labels" line per distinct label set of its
// series, all sorted: a set is its name="value" pairs, sorted, joined by ','
// (the requests of the test are fixed, so the values are too: result="hit",
// route="/healthz", le="0.0025").
std::string NamesOf(const std::string& exposition) {
  std::map<std::string, std::string> types;
  std::map<std::string, std::set<std::string>> label_sets;
  std::istringstream in(exposition);
  std::string line;
  std::string family;
  while (std::getline(in, line)) {
    if (line.rfind("# TYPE ", 0) == 0) {
      std::istringstream fields(line.substr(7));
      std::string type;
      fields >> family >> type;
      types[family] = type;
      label_sets[family];
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::set<std::string> pairs;
    const size_t open = line.find('{');
    if (open != std::string::npos && open < line.find(' ')) {
      // Label values are quoted and may hold ',' or '=': walk the quotes.
      size_t pos = open + 1;
      while (pos < line.size() && line[pos] != '}') {
        const size_t start = pos;
        pos = line.find("=\"", pos) + 2;
        while (pos < line.size() && line[pos] != '"') {
          pos += line[pos] == '\\' ? 2 : 1;
        }
        pos += 1;  // closing quote
        pairs.insert(line.substr(start, pos - start));
        if (pos < line.size() && line[pos] == ',') ++pos;
      }
    }
    std::string joined;
    for (const std::string& p : pairs) joined += (joined.empty() ? "" : ",") + p;
    label_sets[family].insert(joined);
  }
  std::string out;
  for (const auto& [name, type] : types) {
    out += name + " " + type + "\n";
    for (const std::string& s : label_sets[name]) {
      out += "  " + (s.empty() ? std::string("-") : s) + "\n";
    }
  }
  return out;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MetricsNamesTest, DaemonRendersTheGoldenNamesAndLabels) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("iom_metrics_names_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  iom::testing::DaemonOptions options;
  options.data_dir = (dir / "data").string();
  options.log_path = (dir / "iomd.log").string();
  iom::testing::DaemonProcess daemon(options);
  ASSERT_TRUE(daemon.Start()) << daemon.Log();
  httplib::Client client("127.0.0.1", daemon.port());
  // One connection: a request is counted after its response is written and
  // before the next request on the connection is read, so the scrape sees
  // every earlier request (on fresh connections it could race them).
  client.set_keep_alive(true);
  // One request of each kind a fresh daemon answers, so the labelled
  // families have a series: a probe, a read, a 404, a rejected body.
  ASSERT_TRUE(client.Get("/healthz"));
  ASSERT_TRUE(client.Get("/v1/tasks"));
  ASSERT_TRUE(client.Get("/v1/instances/no-such-instance"));
  ASSERT_TRUE(client.Post("/v1/recall", "{", "text/plain"));
  ASSERT_TRUE(client.Get("/metrics"));
  httplib::Result scrape = client.Get("/metrics");
  ASSERT_TRUE(scrape);
  ASSERT_EQ(scrape->status, 200);
  const std::string names = NamesOf(scrape->body);
  daemon.Stop();
  std::filesystem::remove_all(dir);

  if (const char* out = std::getenv("IOM_WRITE_METRICS_GOLDEN")) {
    std::ofstream(out) << names;
    GTEST_SKIP() << "wrote " << out;
  }
  const std::string golden =
      Slurp(std::string(IOM_SOURCE_DIR) +
            "/server/metrics/test/metrics_names.golden");
  ASSERT_FALSE(golden.empty()) << "golden file missing";
  EXPECT_EQ(names, golden);
}

}  // namespace
}  // namespace iom::metrics
