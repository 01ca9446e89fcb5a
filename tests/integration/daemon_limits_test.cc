// Hostile and malformed requests against the real daemon: rejected with the
// JSON error, nothing stored, and the daemon keeps serving.
#include <sys/socket.h>
#include <unistd.h>

#include "tests/integration/daemon_fixture.h"
#include "tests/support/loopback.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

// Sends raw bytes on a fresh connection and returns what came back.
std::string RawExchange(int port, const std::string& request) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) return "";
  timeval timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  (void)!::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof(buf), 0)) > 0) {
    out.append(buf, static_cast<size_t>(n));
    if (out.find("\r\n\r\n") != std::string::npos &&
        out.find("}}") != std::string::npos) {
      break;
    }
  }
  ::close(fd);
  return out;
}

int StatusOf(const std::string& response) {
  if (response.size() < 12) return 0;
  return std::atoi(response.substr(9, 3).c_str());
}

// A PNG header (signature + IHDR) declaring huge dimensions.
std::string HugePngHeader() {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  png += std::string("\x00\x00\x00\x0dIHDR", 8);
  png +=
      std::string("\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x02\x00\x00\x00", 13);
  png += std::string(4, '\0');  // CRC (not checked before the size gate)
  png += std::string("\x00\x00\x00\x00IDAT\x35\xaf\x06\x1e", 12);
  png += std::string("\x00\x00\x00\x00IEND\xae\x42\x60\x82", 12);
  return png;
}

TEST_F(DaemonTest, RejectsHostileBodiesBeforeReadingThem) {
  StartDaemon({"--max-body-mb", "1"});
  const int port = daemon_->port();
  // Declared oversized body, never sent.
  EXPECT_EQ(StatusOf(RawExchange(port,
                                 "POST /v1/recall HTTP/1.1\r\nHost: x\r\n"
                                 "Content-Type: application/json\r\n"
                                 "Content-Length: 900000000\r\n\r\n")),
            413);
  EXPECT_EQ(StatusOf(RawExchange(port,
                                 "POST /v1/recall HTTP/1.1\r\nHost: x\r\n"
                                 "Transfer-Encoding: chunked\r\n\r\n"
                                 "5\r\nhello\r\n0\r\n\r\n")),
            411);
  EXPECT_EQ(StatusOf(RawExchange(port,
                                 "POST /v1/recall HTTP/1.1\r\nHost: x\r\n"
                                 "Content-Encoding: gzip\r\n"
                                 "Content-Length: 4\r\n\r\nabcd")),
            415);
  EXPECT_EQ(Send("GET", "/healthz").status, 200);  // still serving
}

TEST_F(DaemonTest, RejectsBadImagesAndJson) {
  StartDaemon();
  const std::string jpeg = SceneJpeg(1, 0);
  struct Case {
    std::string what;
    json body;
    int status;
  };
  const std::vector<Case> cases = {
      {"truncated JPEG",
       {{"task", "door"}, {"image", Image(jpeg.substr(0, jpeg.size() / 2))}},
       400},
      {"huge declared dimensions",
       {{"task", "door"}, {"image", Image(HugePngHeader())}},
       413},
      {"GIF",
       {{"task", "door"}, {"image", Image("GIF89a\x01\x00\x01\x00")}},
       415},
      {"bad base64", {{"task", "door"}, {"image", {{"data", "%%%"}}}}, 400},
      {"image of the wrong type", {{"task", "door"}, {"image", 42}}, 400},
      {"unknown field", {{"task", "door"}, {"imgae", "x"}}, 400},
  };
  for (const Case& c : cases) {
    Reply r = Post("/v1/recall", c.body);
    EXPECT_EQ(r.status, c.status) << c.what << ": " << r.raw;
    EXPECT_TRUE(r.body.contains("error")) << c.what;
  }
  const std::string deep =
      "{\"task\":" + std::string(5000, '[') + std::string(5000, ']') + "}";
  EXPECT_EQ(Send("POST", "/v1/recall", deep).status, 400);
  EXPECT_EQ(Send("POST", "/v1/encounters",
                 "{\"task\":\"door\",\"object_key\":\"x\",\"success\":true,"
                 "\"actions\":[[NaN]]}")
                .status,
            400);
  EXPECT_EQ(Send("GET", "/v1/instances/99999999999999999999999").status, 400);
  EXPECT_EQ(Send("GET", "/v1/instances/..%2F..%2Fetc").status, 404);
  EXPECT_EQ(
      Post("/v1/encounters", {{"task", "door"},
                              {"object_key", "x"},
                              {"success", true},
                              {"first_frame", Image(jpeg.substr(0, 100))}})
          .status,
      400);
  EXPECT_TRUE(Send("GET", "/v1/instances").body["data"].empty());
}

}  // namespace
}  // namespace iom::testing
