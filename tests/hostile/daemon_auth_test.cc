// Authentication over the real daemon, beyond tests/integration's
// IOM_TOKENS check: a tokens file of sha256 lines made with
// `iomd --hash-token`, scopes, the warnings for world-readable files and
// plain tokens, start-up refusals, 401 before any body byte, and the
// failed-authentication rate limit.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>

#include "tests/hostile/raw_http.h"
#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

// A response header's value ("" when absent).
std::string HeaderOf(const httplib::Headers& headers, const std::string& key) {
  auto it = headers.find(key);
  return it == headers.end() ? "" : it->second;
}

// Runs a command and returns its standard output.
std::string Capture(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

std::string Iomd() { return std::string(IOM_BIN_DIR) + "/iomd"; }

// `iomd --hash-token`, checked against coreutils' sha256sum.
std::string HashToken(const std::string& token) {
  std::string hash = Capture(Iomd() + " --hash-token " + token);
  while (!hash.empty() && hash.back() == '\n') hash.pop_back();
  const std::string reference =
      Capture("printf %s " + token + " | sha256sum").substr(0, 64);
  EXPECT_EQ(hash, "sha256:" + reference);
  return hash;
}

httplib::Headers Bearer(const std::string& token) {
  return {{"Authorization", "Bearer " + token}};
}

class DaemonAuthTest : public DaemonTest {
 protected:
  std::string WriteTokens(const std::string& text, mode_t mode) {
    const std::string path = (dir_ / "tokens").string();
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
  }
  std::string TokensText() {
    return "# name scope token\n"
           "dashboard read " +
           HashToken("read-aaaaaaaaaaaaaaaa") +
           "\n"
           "robot-7\twrite\t" +
           HashToken("write-bbbbbbbbbbbbbbbb") +
           "  # a robot\n"
           "\n"
           "operator admin " +
           HashToken("admin-cccccccccccccccc") + "\n";
  }
  // iomd with `args` only (no --listen of the fixture's); true if it
  // started, with its log in *log.
  bool StartRaw(const std::vector<std::string>& args, std::string* log) {
    std::vector<std::string> argv = {Iomd()};
    argv.insert(argv.end(), args.begin(), args.end());
    ChildProcess p(argv, {}, (dir_ / "raw.log").string(),
                   "iomd: listening on port ([0-9]+)");
    const bool started = p.Start();
    *log = p.Log();
    return started;
  }
};

TEST_F(DaemonAuthTest, TokensFileOfHashesWithScopes) {
  StartDaemon({"--tokens-file", WriteTokens(TokensText(), 0600)});
  const std::string log = daemon_->Log();
  EXPECT_NE(log.find("auth=bearer tokens=3"), std::string::npos) << log;
  EXPECT_EQ(log.find("readable by every user"), std::string::npos);
  EXPECT_EQ(Send("GET", "/healthz").status, 200);
  EXPECT_EQ(Send("GET", "/readyz").status, 200);
  Reply none = Send("GET", "/v1/instances");
  EXPECT_EQ(none.status, 401);
  EXPECT_EQ(none.body["error"]["code"], "unauthenticated");
  EXPECT_NE(HeaderOf(none.headers, "WWW-Authenticate").find("Bearer"),
            std::string::npos);
  const std::string read = "read-aaaaaaaaaaaaaaaa",
                    write = "write-bbbbbbbbbbbbbbbb",
                    admin = "admin-cccccccccccccccc";
  // The hash itself is not a token.
  EXPECT_EQ(Send("GET", "/v1/instances", "", Bearer(HashToken(read))).status,
            401);
  EXPECT_EQ(Send("GET", "/v1/instances", "", Bearer(read)).status, 200);
  EXPECT_EQ(
      Send("GET", "/v1/instances", "", {{"Authorization", "bEaReR " + read}})
          .status,
      200);
  EXPECT_EQ(Send("GET", "/v1/instances", "",
                 {{"Authorization", "Basic cmVhZDpyZWFk"}})
                .status,
            401);
  EXPECT_EQ(Send("GET", "/v1/instances?access_token=" + read).status, 401);
  const json enc = {{"task", "door"},
                    {"object_key", "auth"},
                    {"operations", Ops({{"open-door", "succeeded"}})},
                    {"success", true}};
  EXPECT_EQ(Post("/v1/encounters", enc, Bearer(read)).status, 403);
  Reply made = Post("/v1/encounters", enc, Bearer(write));
  ASSERT_EQ(made.status, 201) << made.raw;
  const std::string inst =
      "/v1/instances/" +
      std::to_string(made.body["instance_id"].get<int64_t>());
  EXPECT_EQ(
      Send("PUT", "/v1/tasks/knob", R"({"instruction":"x"})", Bearer(write))
          .status,
      403);
  EXPECT_EQ(Send("POST", "/v1/admin/backup", "", Bearer(write)).status, 403);
  EXPECT_EQ(Send("DELETE", inst, "", Bearer(write)).status, 403);
  EXPECT_EQ(Send("DELETE", inst, "", Bearer(admin)).status, 204);
  // Neither tokens nor their hashes reach the log.
  const std::string after = daemon_->Log();
  for (const std::string& t : {read, write, admin}) {
    EXPECT_EQ(after.find(t), std::string::npos) << t;
  }
  EXPECT_NE(after.find("principal=robot-7"), std::string::npos);
}

TEST_F(DaemonAuthTest, WorldReadableFileAndPlainTokensAreLoadedWithWarnings) {
  StartDaemon(
      {"--tokens-file",
       WriteTokens(TokensText() + "dev read plain:dev-dddddddddddddddd\n",
                   0644)});
  const std::string log = daemon_->Log();
  EXPECT_NE(log.find("readable by every user"), std::string::npos) << log;
  EXPECT_NE(log.find("plain text"), std::string::npos) << log;
  EXPECT_EQ(log.find("dev-dddddddddddddddd"), std::string::npos);
  EXPECT_EQ(Send("GET", "/v1/tasks", "", Bearer("dev-dddddddddddddddd")).status,
            200);
}

TEST_F(DaemonAuthTest, BadTokensAndExposureRefuseToStart) {
  struct Case {
    const char* what;
    std::string tokens;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"unknown scope", "robot root sha256:" + std::string(64, 'a') + "\n",
       "scope must be read, write or admin"},
      {"short hash", "robot write sha256:abcd\n", "64 hex digits"},
      {"duplicate name", "a read plain:token-one\na write plain:token-two\n",
       "tokens:2: duplicate token name"},
      {"same token twice",
       "a read plain:same-token\nb write plain:same-token\n",
       "is the same as the token of"},
      {"token outside token68", "a read plain:has space\n",
       "tokens:1: expected 'name scope"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::string log;
    EXPECT_FALSE(StartRaw(
        {"--listen", "127.0.0.1:0", "--data-dir", (dir_ / "data").string(),
         "--tokens-file", WriteTokens(c.tokens, 0600)},
        &log));
    EXPECT_NE(log.find(c.message), std::string::npos) << log;
  }
  std::string log;
  EXPECT_FALSE(StartRaw(
      {"--listen", "0.0.0.0:0", "--data-dir", (dir_ / "data").string()}, &log));
  EXPECT_NE(log.find("refusing to serve 0.0.0.0 without tokens"),
            std::string::npos)
      << log;
  EXPECT_FALSE(StartRaw(
      {"--listen", "127.0.0.1:0", "--data-dir", (dir_ / "data").string(),
       "--tokens-file", (dir_ / "missing").string()},
      &log));
}

TEST_F(DaemonAuthTest, UnauthenticatedIsRefusedBeforeTheBody) {
  StartDaemon({"--tokens-file", WriteTokens(TokensText(), 0600)});
  // 60 MB announced, none sent: the 401 comes at once, and the connection
  // closes (the unsent body must never be parsed as a request).
  RawReply r = RawExchange(daemon_->port(),
                           "POST /v1/encounters HTTP/1.1\r\nHost: x\r\n"
                           "Content-Type: application/json\r\n"
                           "Content-Length: 60000000\r\n\r\n");
  EXPECT_EQ(r.status, 401) << r.bytes;
  // With Expect: 100-continue the client is told no before it sends.
  r = RawExchange(daemon_->port(),
                  "POST /v1/encounters HTTP/1.1\r\nHost: x\r\n"
                  "Content-Type: application/json\r\nExpect: 100-continue\r\n"
                  "Authorization: Bearer wrong-token\r\n"
                  "Content-Length: 60000000\r\n\r\n");
  EXPECT_EQ(r.status, 401) << r.bytes;
  EXPECT_EQ(r.bytes.find("100 Continue"), std::string::npos);
}

TEST_F(DaemonAuthTest, FailedAuthenticationsAreRateLimitedPerAddress) {
  StartDaemon({"--tokens-file", WriteTokens(TokensText(), 0600)});
  int unauthorized = 0;
  for (int i = 0; i < 10; ++i) {
    unauthorized +=
        Send("GET", "/v1/tasks", "", Bearer("guess-" + std::to_string(i)))
            .status == 401;
  }
  EXPECT_EQ(unauthorized, 10);
  Reply limited = Send("GET", "/v1/tasks", "", Bearer("guess-10"));
  EXPECT_EQ(limited.status, 429) << limited.raw;
  EXPECT_EQ(limited.body["error"]["code"], "resource_exhausted");
  const std::string retry = HeaderOf(limited.headers, "Retry-After");
  EXPECT_GT(std::atoi(retry.c_str()), 0) << retry;
  // While limited, the address gets 429 even with a good token (a guesser
  // cannot learn that a guess was right); the probes stay open.
  EXPECT_EQ(
      Send("GET", "/v1/tasks", "", Bearer("read-aaaaaaaaaaaaaaaa")).status,
      429);
  EXPECT_EQ(Send("GET", "/healthz").status, 200);
  Reply metrics = Send("GET", "/metrics");
  EXPECT_EQ(metrics.status, 429);
}

}  // namespace
}  // namespace iom::testing
