// The mock VLM process itself, over HTTP: how it reads prompts, shapes its
// answers by the request's schema, and obeys its switches (command line and
// runtime), reproducibly for a seed.
#include <gtest/gtest.h>
#include <httplib.h>

#include "server/vlm/test/integration_fixture.h"
#include "server/vlm/wire.h"

namespace iom::vlm::testing {
namespace {

using nlohmann::json;
using MockTest = VlmIntegrationTest;

json Body(const ChoiceRequest& req) {
  VlmConfig config;
  config.model = "m";
  return json::parse(*BuildRequestBody(req, config));
}

// The content of a chat answer (empty if the status is not 200).
std::string Content(MockVlmProcess& mock, const json& body,
                    const std::string& path = "/v1/chat/completions") {
  std::string response;
  if (mock.Post(path, body.dump(), &response) != 200) return "";
  return json::parse(response)["choices"][0]["message"]["content"];
}

TEST_F(MockTest, PicksTheCandidateThatIsTheLongestSuffixOfTheLog) {
  DistillationInput bottle;
  bottle.instruction = "open the bottle";
  bottle.candidates = {{"lift-cap"},
                       {"rotate-cap", "lift-cap"},
                       {"rotate-cap", "rotate-cap", "lift-cap"}};
  bottle.operations = {
      {"lift-cap", Outcome::kFailed},    {"rotate-cap", Outcome::kUnknown},
      {"lift-cap", Outcome::kFailed},    {"rotate-cap", Outcome::kUnknown},
      {"rotate-cap", Outcome::kUnknown}, {"lift-cap", Outcome::kUnknown}};
  EXPECT_EQ(Content(*mock_, Body(DistillRequest(bottle))), R"({"choice":2})");
  bottle.operations = {{"rotate-cap", Outcome::kUnknown},
                       {"push-cap", Outcome::kUnknown}};  // no suffix
  EXPECT_EQ(Content(*mock_, Body(DistillRequest(bottle))), R"({"choice":0})");
  bottle.operations.clear();
  EXPECT_EQ(Content(*mock_, Body(DistillRequest(bottle)), "/chat/completions"),
            R"({"choice":0})");
}

TEST_F(MockTest, ShapesTheAnswerAsTheSchemaAsks) {
  json body = Body(DistillRequest());
  json& schema = body["response_format"]["json_schema"]["schema"];
  schema["properties"] = {
      {"procedure", {{"type", "string"}, {"enum", {"0", "1"}}}}};
  schema["required"] = {"procedure"};
  EXPECT_EQ(Content(*mock_, body), R"({"procedure":"1"})");
  body["response_format"] = {{"type", "json_object"}};
  EXPECT_EQ(Content(*mock_, body), R"({"choice":1})");
  body.erase("response_format");
  EXPECT_EQ(Content(*mock_, body), R"({"choice":1})");
}

TEST_F(MockTest, RejectsRequestsItCannotRead) {
  std::string response;
  EXPECT_EQ(mock_->Post("/v1/chat/completions", "not json", &response), 400);
  RecallInput in;
  in.query_image = ColourJpeg(3, 2, 1);
  in.candidate_images = {ColourJpeg(3, 2, 1)};
  json body = Body(*BuildRecallRequest(in, PromptLimits{}));
  body["messages"][1]["content"][2]["image_url"]["url"] =
      "data:image/jpeg;base64,AAAA";
  EXPECT_EQ(mock_->Post("/v1/chat/completions", body.dump(), &response), 400);
  EXPECT_NE(response.find("undecodable image"), std::string::npos) << response;
  EXPECT_EQ(MockStat("bad_requests"), 2);
}

TEST_F(MockTest, RuntimeConfigValidatesAndNeverEchoesTheKey) {
  EXPECT_EQ(mock_->Configure({{"no_such_switch", 1}}), 400);
  EXPECT_EQ(mock_->Configure({{"error_rate", 2.0}}), 400);
  EXPECT_EQ(mock_->Configure({{"latency-ms", 5}, {"api_key", "sk-secret"}}),
            200);
  std::string body;
  ASSERT_EQ(mock_->Get("/_mock/config", &body), 200);
  const json config = json::parse(body);
  EXPECT_EQ(config["latency_ms"], 5);
  EXPECT_EQ(config["api_key_set"], true);
  EXPECT_EQ(body.find("sk-secret"), std::string::npos);
  ASSERT_TRUE(mock_->Reset());
  ASSERT_EQ(mock_->Get("/_mock/config", &body), 200);
  EXPECT_EQ(json::parse(body)["latency_ms"], 0);
}

TEST_F(MockTest, FaultSequenceIsReproducibleForASeed) {
  const std::string body = Body(DistillRequest()).dump();
  auto run = [&] {
    std::vector<int> statuses;
    for (int i = 0; i < 16; ++i) {
      std::string response;
      statuses.push_back(mock_->Post("/v1/chat/completions", body, &response));
    }
    return statuses;
  };
  ASSERT_EQ(mock_->Configure({{"error_rate", 0.5}, {"seed", 7}}), 200);
  const std::vector<int> first = run();
  ASSERT_EQ(mock_->Configure({{"seed", 7}}), 200);  // re-seeds
  EXPECT_EQ(run(), first);
  EXPECT_NE(std::count(first.begin(), first.end(), 500), 0);
  EXPECT_NE(std::count(first.begin(), first.end(), 200), 0);
}

TEST(MockCommandLineTest, SwitchesAtStartAndBearerCheck) {
  std::string error;
  auto mock = MockVlmProcess::Start(
      {"--error-rate", "1", "--http-status", "503", "--retry-after", "2",
       "--api-key", "sk-cli", "--model", "cli-model"},
      &error);
  ASSERT_NE(mock, nullptr) << error;
  const std::string body = Body(DistillRequest()).dump();
  std::string response;
  EXPECT_EQ(mock->Post("/v1/chat/completions", body, &response), 401);
  EXPECT_EQ(mock->Post("/v1/chat/completions", body, &response, "Bearer sk-x"),
            401);

  httplib::Client raw("127.0.0.1", mock->port());
  auto res =
      raw.Post("/v1/chat/completions", {{"Authorization", "Bearer sk-cli"}},
               body, "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503);
  EXPECT_EQ(res->get_header_value("Retry-After"), "2");
  EXPECT_EQ(mock->Stats()["unauthorized"], 2);
  EXPECT_EQ(mock->Stats()["injected_errors"], 1);

  std::string models;
  EXPECT_EQ(mock->Get("/v1/models", &models), 401);
}

TEST(MockCommandLineTest, RejectsBadFlags) {
  std::string error;
  EXPECT_EQ(MockVlmProcess::Start({"--error-rate", "3"}, &error), nullptr);
  EXPECT_EQ(MockVlmProcess::Start({"--no-such-flag"}, &error), nullptr);
}

}  // namespace
}  // namespace iom::vlm::testing
