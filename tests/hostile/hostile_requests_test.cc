// Hostile requests against the real iomd, one table row each: what is
// sent, the status expected, and that the daemon still serves a normal
// request afterwards (and stored nothing). The rows cover framing attacks
// (oversized, chunked, compressed and smuggled bodies), header floods and
// slow headers, and bodies that are valid HTTP but hostile JSON, images or
// ids. docs/security.md lists them with the answers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>

#include "tests/hostile/raw_http.h"
#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

std::string Request(const std::string& method, const std::string& target,
                    const std::string& body,
                    const std::string& extra_headers = "",
                    const std::string& type = "application/json") {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: iomd\r\n";
  if (!type.empty()) r += "Content-Type: " + type + "\r\n";
  r += extra_headers;
  if (method != "GET" || !body.empty()) {
    r += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  }
  return r + "\r\n" + body;
}

std::string Post(const std::string& target, const std::string& body,
                 const std::string& extra_headers = "") {
  return Request("POST", target, body, extra_headers);
}

std::string Base64Of(const std::string& bytes) { return Base64Encode(bytes); }

// A valid JPEG of one flat colour: tiny on the wire, `side`² pixels once
// decoded (a decompression bomb inside the pixel cap).
std::string FlatJpeg(int width, int height) {
  cv::Mat m(height, width, CV_8UC3, cv::Scalar(90, 140, 200));
  std::vector<uchar> buf;
  cv::imencode(".jpg", m, buf, {cv::IMWRITE_JPEG_QUALITY, 50});
  return std::string(buf.begin(), buf.end());
}

struct Row {
  std::string what;
  std::vector<std::string> chunks;  // sent in order
  std::set<int> expected;           // acceptable first status
  int gap_ms = 0;                   // between chunks (slow clients)
  bool single_response = false;     // a smuggled second request must not
                                    // be answered
};

std::vector<Row> Rows() {
  std::vector<Row> rows;
  auto add = [&](std::string what, std::string request,
                 std::set<int> expected) {
    Row r;
    r.what = std::move(what);
    r.chunks = {std::move(request)};
    r.expected = std::move(expected);
    rows.push_back(std::move(r));
  };
  const std::string recall = R"({"task":"door","object_key":"hostile"})";
  // --- framing and size ---
  add("declared oversized body, never sent",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/json\r\n"
      "Content-Length: 900000000\r\n\r\n",
      {413});
  add("actual oversized body (2 MiB sent, cap 1 MiB)",
      Post("/v1/recall", std::string(2 << 20, ' ')), {413});
  add("body longer than its Content-Length (the rest is garbage, not a "
      "request)",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/json\r\n"
      "Content-Length: " +
          std::to_string(recall.size()) + "\r\n\r\n" + recall +
          std::string(64 << 10, 'A'),
      {200});
  add("chunked body",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/json\r\n"
      "Transfer-Encoding: chunked\r\n\r\n5\r\nhello\r\n0\r\n\r\n",
      {411});
  add("gzip body",
      Post("/v1/recall", "\x1f\x8b\x08\x00", "Content-Encoding: gzip\r\n"),
      {415});
  add("POST without Content-Length",
      "POST /v1/encounters HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/json\r\n\r\n",
      {411});
  add("two different Content-Lengths",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/json\r\n"
      "Content-Length: 2\r\nContent-Length: 40\r\n\r\n{}",
      {400});
  add("negative Content-Length",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n",
      {400});
  add("Content-Length beyond 64 bits",
      "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Length: "
      "99999999999999999999999\r\n\r\n",
      {400});
  {
    std::string flood = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
    for (int i = 0; i < 10000; ++i)
      flood += "X-H" + std::to_string(i) + ": v\r\n";
    add("10,000 headers", flood + "\r\n", {431});
  }
  add("one 1 MiB header line",
      "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " +
          std::string(1 << 20, 'b') + "\r\n\r\n",
      {431});
  // cpp-httplib drops a request line longer than its buffer without an
  // answer (0: connection closed).
  add("1 MiB request target",
      "GET /" + std::string(1 << 20, 'a') + " HTTP/1.1\r\n\r\n", {0, 414, 431});
  add("NUL byte in a header value",
      std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nX-A: a\0b\r\n\r\n", 44),
      {200, 400});
  add("obsolete header folding",
      "GET /v1/tasks HTTP/1.1\r\nHost: x\r\nX-A: a\r\n  folded\r\n\r\n",
      {200, 400});
  add("not HTTP at all (a TLS ClientHello)",
      "\x16\x03\x01\x02\x05\x01\x02\xfc\x03\x03 hello\r\n\r\n", {0, 400});
  add("unknown method", "BREW /v1/tasks HTTP/1.1\r\nHost: x\r\n\r\n",
      {400, 404, 405});
  add("TRACE", "TRACE /v1/tasks HTTP/1.1\r\nHost: x\r\n\r\n", {400, 405});
  {
    // Smuggling: both Content-Length and Transfer-Encoding, with a second
    // request hidden where one parser would see the end of the body.
    Row r;
    r.what = "CL+TE smuggling, second request must not be served";
    r.chunks = {
        "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Type: "
        "application/json\r\n"
        "Content-Length: 44\r\nTransfer-Encoding: chunked\r\n\r\n"
        "0\r\n\r\nDELETE /v1/instances/1 HTTP/1.1\r\nHost: x\r\n\r\n"};
    r.expected = {400, 411};
    r.single_response = true;
    rows.push_back(r);
    r.what = "TE with an obfuscated value (\"chunked \" / \"xchunked\")";
    r.chunks = {
        "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\n"
        "Transfer-Encoding: xchunked\r\nTransfer-Encoding : chunked\r\n\r\n"
        "0\r\n\r\nDELETE /v1/instances/1 HTTP/1.1\r\nHost: x\r\n\r\n"};
    r.expected = {400, 411};
    rows.push_back(r);
    r.what = "a body that is itself a request, on a refused (413) request";
    r.chunks = {
        "POST /v1/recall HTTP/1.1\r\nHost: x\r\nContent-Length: "
        "999999999\r\n\r\n"
        "DELETE /v1/instances/1 HTTP/1.1\r\nHost: x\r\n\r\n"};
    r.expected = {413};
    rows.push_back(r);
  }
  // --- hostile JSON ---
  add("invalid UTF-8 in a JSON string",
      Post("/v1/recall", "{\"task\":\"door\",\"object_key\":\"\xc3\x28\xff\"}"),
      {400});
  add("overlong UTF-8 encoding of '/'",
      Post("/v1/recall", "{\"task\":\"door\",\"object_key\":\"\xc0\xaf\"}"),
      {400});
  add("lone UTF-16 surrogate escape",
      Post("/v1/recall", R"({"task":"door","object_key":"\ud800"})"), {400});
  add("NaN",
      Post(
          "/v1/encounters",
          R"({"task":"door","object_key":"x","success":true,"actions":[[NaN]]})"),
      {400});
  add("1e999 (overflows a double)",
      Post(
          "/v1/encounters",
          R"({"task":"door","object_key":"x","success":true,"actions":[[1e999]]})"),
      {400});
  add("huge integer id",
      Post(
          "/v1/encounters",
          R"({"task":"door","recall_id":123456789012345678901234567890,"success":true})"),
      {400});
  add("negative id",
      Post("/v1/encounters",
           R"({"task":"door","instance_id":-5,"success":true})"),
      {400});
  add("wrong type: task is a number",
      Post("/v1/recall", R"({"task":5,"object_key":"k"})"), {400});
  add("wrong type: success is a string",
      Post("/v1/encounters",
           R"({"task":"door","object_key":"k","success":"yes"})"),
      {400});
  add("wrong type: operations is an object",
      Post(
          "/v1/encounters",
          R"({"task":"door","object_key":"k","success":true,"operations":{}})"),
      {400});
  add("wrong type: body is an array", Post("/v1/recall", "[1,2,3]"), {400});
  add("wrong type: body is a bare string", Post("/v1/recall", "\"door\""),
      {400});
  add("empty body", Post("/v1/recall", ""), {400, 411});
  add("trailing garbage after the JSON", Post("/v1/recall", recall + " {}"),
      {400});
  add("duplicate keys",
      Post("/v1/recall", R"({"task":"door","task":"lamp","object_key":"k"})"),
      {400});
  add("duplicate keys nested",
      Post(
          "/v1/encounters",
          R"({"task":"door","object_key":"k","success":true,"operations":[{"op":"open-door","op":"turn-clockwise"}]})"),
      {400});
  add("absurdly nested arrays (100,000 levels)",
      Post("/v1/recall", "{\"task\":" + std::string(100000, '[') +
                             std::string(100000, ']') + "}"),
      {400});
  add("absurdly nested objects",
      Post("/v1/recall",
           [] {
             std::string s;
             for (int i = 0; i < 20000; ++i) s += "{\"a\":";
             return s + "1" + std::string(20000, '}');
           }()),
      {400});
  add("a million-element array",
      Post(
          "/v1/encounters",
          "{\"task\":\"door\",\"object_key\":\"k\",\"success\":true,"
          "\"actions\":[" +
              [] {
                std::string s = "[0]";
                for (int i = 0; i < 1000000; ++i) s += ",[0]";
                return s;
              }() +
              "]}"),
      {400, 413});
  add("a 300-byte task name",
      Post("/v1/recall",
           "{\"task\":\"" + std::string(300, 'a') + "\",\"object_key\":\"k\"}"),
      {400});
  add("an op the task does not have",
      Post(
          "/v1/encounters",
          R"({"task":"door","object_key":"k","success":true,"operations":[{"op":"rm -rf /","outcome":"succeeded"}]})"),
      {422});
  add("unknown task",
      Post("/v1/recall", R"({"task":"../../etc/passwd","object_key":"k"})"),
      {400, 404, 422});
  add("task registration whose name is not a string",
      Request("PUT", "/v1/tasks/knob", R"({"name":5,"instruction":"x"})"),
      {400, 422});
  add("task registration with a huge state space",
      Request("PUT", "/v1/tasks/big",
              [] {
                json vars = json::object();
                for (int i = 0; i < 16; ++i) {
                  vars["v" + std::to_string(i)] = {{"range", {0, 63}},
                                                   {"hidden", true}};
                }
                vars["done"] = {{"values", {false, true}}, {"initial", false}};
                return json({{"name", "big"},
                             {"instruction", "x"},
                             {"variables", vars},
                             {"operations",
                              {{"go", {{"effects", {{"done", true}}}}}}},
                             {"goal", {{"done", true}}}})
                    .dump();
              }()),
      {400, 422});
  // --- hostile images ---
  add("image that is not base64",
      Post("/v1/recall", R"({"task":"door","image":{"data":"%%%%"}})"), {400});
  add("GIF disguised as a JPEG data URL",
      Post("/v1/recall",
           "{\"task\":\"door\",\"image\":\"data:image/jpeg;base64," +
               Base64Of("GIF89a\x01\x00\x01\x00\x00\x00\x00") + "\"}"),
      {415});
  add("JPEG with nothing after its header",
      Post("/v1/recall",
           "{\"task\":\"door\",\"image\":\"" +
               Base64Of(std::string("\xff\xd8\xff\xe0\x00\x10JFIF", 10)) +
               "\"}"),
      {400});
  add("JPEG declaring 65500 x 65500 pixels",
      Post(
          "/v1/recall", "{\"task\":\"door\",\"image\":\"" +
                            [] {
                              std::string j = FlatJpeg(16, 16);
                              // Rewrite the SOF0 dimensions in place.
                              const size_t sof = j.find("\xff\xc0");
                              j[sof + 5] = '\xff';
                              j[sof + 6] = '\xdc';
                              j[sof + 7] = '\xff';
                              j[sof + 8] = '\xdc';
                              return Base64Of(j);
                            }() +
                            "\"}"),
      {413});
  add("decompression bomb inside the pixel cap (6000 x 6000 flat JPEG)",
      Post("/v1/recall", "{\"task\":\"door\",\"image\":\"" +
                             Base64Of(FlatJpeg(6000, 6000)) + "\"}"),
      {200});
  add("multipart upload with 100 parts",
      Request(
          "POST", "/v1/recall",
          [] {
            std::string b;
            for (int i = 0; i < 100; ++i) {
              b += "--B\r\nContent-Disposition: form-data; name=\"p" +
                   std::to_string(i) + "\"\r\n\r\nx\r\n";
            }
            return b + "--B--\r\n";
          }(),
          "", "multipart/form-data; boundary=B"),
      {400, 413});
  add("multipart with no closing boundary",
      Request(
          "POST", "/v1/recall",
          "--B\r\nContent-Disposition: form-data; name=\"task\"\r\n\r\ndoor",
          "", "multipart/form-data; boundary=B"),
      {400});
  // --- hostile ids and paths ---
  add("path traversal in an instance id",
      Request("GET", "/v1/instances/..%2F..%2Fetc%2Fpasswd", ""), {400, 404});
  add("dot-dot segments",
      Request("GET", "/v1/instances/../../../etc/passwd", ""), {400, 404});
  add("dot-dot as the id", Request("GET", "/v1/instances/..", ""), {400, 404});
  add("id with a NUL", Request("GET", "/v1/instances/1%00.jpg", ""),
      {400, 404});
  add("id beyond 64 bits",
      Request("GET", "/v1/instances/99999999999999999999999", ""), {400});
  add("id zero", Request("GET", "/v1/encounters/0", ""), {400, 404});
  add("task name with traversal",
      Request("GET", "/v1/tasks/..%2F..%2Fetc%2Fpasswd", ""), {400, 404});
  add("procedure override for an unknown task",
      Request("PUT", "/v1/instances/1/procedures/%2e%2e",
              R"({"procedure":["x"]})"),
      {400, 404, 422});
  add("query with 2,000 parameters",
      Request(
          "GET",
          "/v1/instances?" +
              [] {
                std::string q = "limit=1";
                for (int i = 0; i < 2000; ++i)
                  q += "&a" + std::to_string(i) + "=1";
                return q;
              }(),
          ""),
      {200, 400, 414, 431});
  add("limit far beyond its range",
      Request("GET", "/v1/instances?limit=99999999999", ""), {400});
  add("cursor that is not ours",
      Request("GET", "/v1/instances?cursor=%27%3B%20DROP%20TABLE", ""), {400});
  add("a 5000-character bearer token with auth off",
      Request("GET", "/v1/tasks", "",
              "Authorization: Bearer " + std::string(5000, 'a') + "\r\n"),
      {200, 400, 401});
  add("X-Request-ID with CRLF injection attempt",
      Request("GET", "/healthz", "",
              "X-Request-ID: abc%0d%0aSet-Cookie: x=1\r\n"),
      {200});
  {
    // Slowloris: one byte every 1.5 s; the daemon cuts it off at its
    // header deadline (3 s here) while serving others (checked below).
    Row r;
    r.what = "slow headers, one byte every 1.5 s";
    const std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    for (char c : head) r.chunks.emplace_back(1, c);
    r.gap_ms = 1500;
    r.expected = {0, 408};
    rows.push_back(r);
  }
  return rows;
}

class HostileRequestTest : public DaemonTest {
 protected:
  // iomd's resident set (its own /metrics gauge), in MiB; -1 if absent.
  double RssMib() {
    const std::string text = Send("GET", "/metrics").raw;
    const std::string name = "iom_process_resident_memory_bytes ";
    const size_t at = text.find("\n" + name);
    if (at == std::string::npos) return -1;
    return std::atof(text.c_str() + at + 1 + name.size()) / (1 << 20);
  }

  // The daemon still serves a normal client: probe, read and a recall.
  void ExpectServing(const std::string& after) {
    Reply health = Send("GET", "/healthz");
    EXPECT_EQ(health.status, 200) << "after " << after;
    Reply recall =
        Post("/v1/recall", {{"task", "microwave"}, {"object_key", "known"}});
    EXPECT_EQ(recall.status, 200) << "after " << after << ": " << recall.raw;
    EXPECT_EQ(recall.body["kind"], "recalled") << "after " << after;
  }
};

TEST_F(HostileRequestTest, EveryRowIsRefusedAndTheDaemonKeepsServing) {
  StartDaemon({"--max-body-mb", "1", "--header-timeout-ms", "3000",
               "--worker-threads", "8"});
  ASSERT_EQ(
      Post("/v1/encounters", {{"task", "microwave"},
                              {"object_key", "known"},
                              {"operations", Ops({{"open-door", "succeeded"}})},
                              {"success", true}})
          .status,
      201);
  const std::vector<Row> rows = Rows();
  const double rss_before = RssMib();
  std::string report;
  for (const Row& row : rows) {
    SCOPED_TRACE(row.what);
    std::atomic<bool> slow_done{false};
    std::atomic<int> served_meanwhile{0}, failed_meanwhile{0};
    std::thread others;
    if (row.gap_ms > 0) {
      // Other robots keep being served while the slow client trickles.
      others = std::thread([&] {
        httplib::Client c("127.0.0.1", daemon_->port());
        c.set_read_timeout(10, 0);
        while (!slow_done) {
          auto res = c.Get("/v1/tasks");
          (res && res->status == 200 ? served_meanwhile : failed_meanwhile)++;
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
    }
    const RawReply reply = RawExchange(
        daemon_->port(), row.chunks, std::chrono::milliseconds(row.gap_ms),
        std::chrono::seconds(15), !row.single_response);
    slow_done = true;
    if (others.joinable()) others.join();
    EXPECT_TRUE(row.expected.count(reply.status))
        << "got " << reply.status << ": " << reply.bytes.substr(0, 300);
    if (reply.status >= 400) {
      // Refusals carry the JSON error body.
      const size_t body = reply.bytes.find("\r\n\r\n");
      EXPECT_NE(reply.bytes.find("\"error\"", body), std::string::npos)
          << reply.bytes.substr(0, 300);
    }
    if (row.single_response) {
      EXPECT_EQ(reply.responses, 1) << reply.bytes;
    }
    if (row.gap_ms > 0) {
      EXPECT_GT(served_meanwhile.load(), 10);
      EXPECT_EQ(failed_meanwhile.load(), 0);
    }
    ExpectServing(row.what);
    report += "  " + std::to_string(reply.status) + "  " + row.what + "\n";
  }
  // Nothing any row sent was stored: still the one instance, not deleted.
  Reply list = Send("GET", "/v1/instances");
  EXPECT_EQ(list.body["data"].size(), 1u) << list.raw;
  std::printf("hostile requests: %zu rows\n%s", rows.size(), report.c_str());
  // Reported, not asserted (sanitizer allocators keep what they freed):
  // the idle trim (server_options.h) returns what the rows freed.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  std::printf("hostile requests: iomd RSS %.0f MiB before, %.0f MiB after\n",
              rss_before, RssMib());
}

// Slowloris with more trickling connections than worker threads: heads
// are read by the event loop, so the others are answered while every slow
// head is still under way (each takes its full header deadline).
TEST_F(HostileRequestTest, MoreSlowClientsThanWorkersDoNotDelayOthers) {
  // The slow clients and the test's client share 127.0.0.1: room for
  // all nine heads under the per-address cap.
  StartDaemon({"--header-timeout-ms", "5000", "--worker-threads", "4",
               "--max-pending-heads-per-address", "16"});
  std::atomic<int> slow_finished{0};
  std::vector<std::thread> slow;
  for (int i = 0; i < 8; ++i) {
    slow.emplace_back([&] {
      std::vector<std::string> bytes;
      for (char c : std::string("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")) {
        bytes.emplace_back(1, c);
      }
      RawExchange(daemon_->port(), bytes, std::chrono::milliseconds(700),
                  std::chrono::seconds(10));
      ++slow_finished;
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Reply r = Send("GET", "/v1/tasks");
  const int finished_before = slow_finished.load();
  for (std::thread& t : slow) t.join();
  EXPECT_EQ(r.status, 200);
  // Answered while all 8 slow heads (5 s deadline each) were still open.
  EXPECT_EQ(finished_before, 0);
}

// The per-address caps through iomd's flags: one host's excess slow heads
// get the canned 503, another host is served.
TEST_F(HostileRequestTest, OneHostsSlowHeadsAreCappedPerAddress) {
  StartDaemon({"--max-pending-heads-per-address", "4"});
  std::vector<int> held;
  for (int i = 0; i < 4; ++i) {
    held.push_back(ConnectFrom("127.0.0.2", daemon_->port()));
    ASSERT_GE(held.back(), 0);
    ASSERT_TRUE(SendAll(held.back(), "GET /healthz HTTP/1.1\r\n"));
  }
  std::string refused;
  for (int i = 0; i < 100 && FirstStatusOf(refused) != 503; ++i) {
    const int fd = ConnectFrom("127.0.0.2", daemon_->port());
    refused = ReadSome(fd);
    ::close(fd);
  }
  EXPECT_EQ(FirstStatusOf(refused), 503) << refused;
  EXPECT_NE(refused.find("Retry-After:"), std::string::npos) << refused;
  EXPECT_EQ(Send("GET", "/v1/tasks").status, 200);  // from 127.0.0.1
  for (int fd : held) ::close(fd);
}

// --trusted-proxies: the forwarded address is the client only from the
// proxy; the same header from anyone else is ignored.
TEST_F(HostileRequestTest, ForwardedForIsBelievedOnlyFromTrustedProxies) {
  StartDaemon({"--trusted-proxies", "127.0.0.3", "--max-connections-per-address",
               "1"});
  const std::string get =
      "GET /v1/tasks HTTP/1.1\r\nHost: x\r\nX-Forwarded-For: 10.0.0.1\r\n\r\n";
  // From the proxy: two connections at once despite the cap of 1 (two
  // clients; the same client twice at once would be over its cap).
  const int p1 = ConnectFrom("127.0.0.3", daemon_->port());
  const int p2 = ConnectFrom("127.0.0.3", daemon_->port());
  std::string other = get;
  other.replace(other.find("10.0.0.1"), 8, "10.0.0.2");
  ASSERT_TRUE(SendAll(p1, get) && SendAll(p2, other));
  EXPECT_EQ(FirstStatusOf(ReadSome(p1)), 200);
  EXPECT_EQ(FirstStatusOf(ReadSome(p2)), 200);
  // From another host: the header does not lift the cap off its address.
  const int u1 = ConnectFrom("127.0.0.4", daemon_->port());
  ASSERT_TRUE(SendAll(u1, get));
  EXPECT_EQ(FirstStatusOf(ReadSome(u1)), 200);
  const int u2 = ConnectFrom("127.0.0.4", daemon_->port());
  ASSERT_TRUE(SendAll(u2, get));
  EXPECT_EQ(FirstStatusOf(ReadSome(u2)), 503);
  for (int fd : {p1, p2, u1, u2}) ::close(fd);
}

}  // namespace
}  // namespace iom::testing
