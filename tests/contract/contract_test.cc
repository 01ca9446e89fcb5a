// The wire contract, both ways:
//  - every (method, path) documented in proto/openapi.yaml exists on a
//    running iomd (it answers neither the router's 404 "no route" nor 405);
//  - every route server/api/routes.cc registers (found by a regex over the
//    source, probed on the daemon to prove it is real) is documented.
// Also: error bodies have the documented shape and request id.
#include <gtest/gtest.h>
#include <httplib.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "client/test/iomd_process.h"

namespace iom::contract {
namespace {

using json = nlohmann::json;
using Route = std::pair<std::string, std::string>;  // {"GET", "/v1/tasks"}

std::string SourceFile(const std::string& relative) {
  const char* dir = std::getenv("IOM_SOURCE_DIR");
  std::ifstream in(std::string(dir ? dir : IOM_SOURCE_DIR) + "/" + relative);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Upper(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// The routes of the `paths:` section: "  /path:" lines, then "    get:"
// lines under them (the form proto/openapi.yaml promises to keep).
std::set<Route> DocumentedRoutes(const std::string& yaml) {
  static const std::regex kPath(R"(^  (/[^:\s]*):\s*$)");
  static const std::regex kMethod(
      R"(^    (get|put|post|delete|patch|head|options):\s*$)");
  std::set<Route> routes;
  std::istringstream in(yaml);
  std::string line, path;
  bool in_paths = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') {
      in_paths = line.rfind("paths:", 0) == 0;
      continue;
    }
    std::smatch m;
    if (!in_paths) continue;
    if (std::regex_match(line, m, kPath)) {
      path = m[1].str();
    } else if (!path.empty() && std::regex_match(line, m, kMethod)) {
      routes.insert({Upper(m[1].str()), path});
    }
  }
  return routes;
}

// server.Route("METHOD", "/path", ...) calls, across line breaks.
std::set<Route> RegisteredRoutes(const std::string& source) {
  static const std::regex kRoute(R"re(Route\(\s*"([A-Z]+)",\s*"(/[^"]*)")re");
  std::set<Route> routes;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), kRoute);
       it != std::sregex_iterator(); ++it) {
    routes.insert({(*it)[1].str(), (*it)[2].str()});
  }
  return routes;
}

// A concrete path for a pattern: ids 1, names "microwave".
std::string Concrete(const std::string& pattern) {
  std::string out = std::regex_replace(pattern, std::regex(R"(\{id\})"), "1");
  return std::regex_replace(out, std::regex(R"(\{[a-z_]+\})"), "microwave");
}

struct Answer {
  int status = 0;
  std::string body;
  std::string request_id;
};

class ContractTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    daemon_ = client::testing::IomdProcess::Start({}, &error).release();
    ASSERT_NE(daemon_, nullptr) << error;
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }

  // Sends method to the concrete path, with "{}" as the body of POST/PUT so
  // the request gets past framing checks to the router's verdict.
  static Answer Send(const std::string& method, const std::string& path) {
    httplib::Client c("127.0.0.1", daemon_->port());
    c.set_tcp_nodelay(true);
    c.set_read_timeout(10, 0);
    httplib::Request req;
    req.method = method;
    req.path = path;
    if (method == "POST" || method == "PUT" || method == "PATCH") {
      req.body = "{}";
      req.set_header("Content-Type", "application/json");
    }
    httplib::Result r = c.send(req);
    if (!r) return {};
    return {r->status, r->body, r->get_header_value("X-Request-ID")};
  }

  // The router knows the route: not "no route" 404, not 405.
  static void ExpectRouteExists(const Route& route) {
    const Answer a = Send(route.first, Concrete(route.second));
    ASSERT_NE(a.status, 0) << "no answer for " << route.first << " "
                           << route.second;
    EXPECT_NE(a.status, 405)
        << route.first << " " << route.second << ": " << a.body;
    EXPECT_FALSE(a.status == 404 &&
                 a.body.find("no route for") != std::string::npos)
        << route.first << " " << route.second << ": " << a.body;
  }

  static client::testing::IomdProcess* daemon_;
};

client::testing::IomdProcess* ContractTest::daemon_ = nullptr;

TEST_F(ContractTest, ProbingTellsMissingRoutesApart) {
  const Answer unknown = Send("GET", "/v1/no-such-route");
  EXPECT_EQ(unknown.status, 404);
  EXPECT_NE(unknown.body.find("no route for"), std::string::npos);
  EXPECT_EQ(Send("PATCH", "/v1/tasks/microwave").status, 405);
}

TEST_F(ContractTest, EveryDocumentedRouteExists) {
  const std::set<Route> documented =
      DocumentedRoutes(SourceFile("proto/openapi.yaml"));
  ASSERT_GE(documented.size(), 15u);
  for (const Route& route : documented) ExpectRouteExists(route);
}

TEST_F(ContractTest, EveryRegisteredRouteIsDocumented) {
  const std::set<Route> registered =
      RegisteredRoutes(SourceFile("server/api/routes.cc"));
  const std::set<Route> documented =
      DocumentedRoutes(SourceFile("proto/openapi.yaml"));
  ASSERT_GE(registered.size(), 15u);
  for (const Route& route : registered) {
    ExpectRouteExists(route);  // the regex found a real route
    EXPECT_TRUE(documented.count(route))
        << route.first << " " << route.second
        << " is served but not in proto/openapi.yaml";
  }
  for (const Route& route : documented) {
    EXPECT_TRUE(registered.count(route))
        << route.first << " " << route.second
        << " is documented but not registered in server/api/routes.cc";
  }
}

TEST_F(ContractTest, ErrorBodiesHaveTheDocumentedShape) {
  const std::string yaml = SourceFile("proto/openapi.yaml");
  EXPECT_NE(yaml.find("required: [code, message, request_id]"),
            std::string::npos);
  for (const Route& bad :
       {Route{"GET", "/v1/encounters/424242"}, Route{"GET", "/v1/instances/x"},
        Route{"POST", "/v1/recall"}}) {
    const Answer a = Send(bad.first, bad.second);
    ASSERT_GE(a.status, 400) << bad.second;
    const json body = json::parse(a.body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << a.body;
    ASSERT_TRUE(body.contains("error")) << a.body;
    const json& error = body["error"];
    for (const char* field : {"code", "message", "request_id"}) {
      ASSERT_TRUE(error.contains(field) && error[field].is_string())
          << field << " in " << a.body;
    }
    EXPECT_EQ(error["request_id"], a.request_id);
    EXPECT_NE(yaml.find("- " + error["code"].get<std::string>() + "\n"),
              std::string::npos)
        << error["code"] << " is not in the Error code enum";
  }
}

}  // namespace
}  // namespace iom::contract
