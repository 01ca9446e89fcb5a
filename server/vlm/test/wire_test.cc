#include "server/vlm/wire.h"

#include <gtest/gtest.h>

#include "proto/base64.h"

namespace iom::vlm {
namespace {

using nlohmann::json;

ChoiceRequest Request(int n, bool allow_none) {
  ChoiceRequest r;
  r.schema_name = allow_none ? "iom_recall" : "iom_distillation";
  r.system_prompt = "sys";
  r.user_parts = {ContentPart::Text("hello"),
                  ContentPart::Image("\xFF\xD8\xFFxyz", "image/jpeg")};
  r.num_candidates = n;
  r.allow_none = allow_none;
  return r;
}

VlmConfig Config() {
  VlmConfig c;
  c.base_url = "http://127.0.0.1:1/v1";
  c.model = "test-model";
  return c;
}

TEST(WireTest, RequestBodyIsOpenAiChatWithStrictSchema) {
  auto body = BuildRequestBody(Request(3, false), Config());
  ASSERT_TRUE(body.ok());
  const json j = json::parse(*body);
  EXPECT_EQ(j["model"], "test-model");
  EXPECT_EQ(j["stream"], false);
  EXPECT_EQ(j["temperature"], 0.0);
  EXPECT_EQ(j["max_tokens"], 64);
  EXPECT_EQ(j["messages"][0]["role"], "system");
  EXPECT_EQ(j["messages"][0]["content"], "sys");
  const json& content = j["messages"][1]["content"];
  EXPECT_EQ(content[0], (json{{"type", "text"}, {"text", "hello"}}));
  EXPECT_EQ(content[1]["type"], "image_url");
  EXPECT_EQ(content[1]["image_url"]["url"],
            "data:image/jpeg;base64," + Base64Encode("\xFF\xD8\xFFxyz"));
  const json& rf = j["response_format"];
  EXPECT_EQ(rf["type"], "json_schema");
  EXPECT_EQ(rf["json_schema"]["name"], "iom_distillation");
  EXPECT_EQ(rf["json_schema"]["strict"], true);
  EXPECT_EQ(rf["json_schema"]["schema"], json::parse(R"({"type":"object",
              "properties":{"choice":{"type":"integer","enum":[0,1,2]}},
              "required":["choice"],"additionalProperties":false})"));
}

TEST(WireTest, RecallSchemaAddsAnExplicitNone) {
  EXPECT_EQ(AnswerSchema(Request(2, true))["properties"]["choice"],
            json::parse(R"({"anyOf":[{"type":"integer","enum":[0,1]},
                                     {"type":"string","enum":["none"]}]})"));
}

TEST(WireTest, ConfigShapesTheBody) {
  VlmConfig c = Config();
  c.response_format = ResponseFormat::kJsonObject;
  c.temperature.reset();
  c.use_max_completion_tokens = true;
  c.extra_body_json = R"({"reasoning_effort":"low","temperature":0.2})";
  const json j = json::parse(*BuildRequestBody(Request(2, false), c));
  EXPECT_EQ(j["response_format"], (json{{"type", "json_object"}}));
  EXPECT_FALSE(j.contains("max_tokens"));
  EXPECT_EQ(j["max_completion_tokens"], 64);
  EXPECT_EQ(j["reasoning_effort"], "low");
  EXPECT_EQ(j["temperature"], 0.2);  // extra body wins
  c.response_format = ResponseFormat::kNone;
  c.max_tokens = 0;
  c.extra_body_json.clear();
  const json k = json::parse(*BuildRequestBody(Request(2, false), c));
  EXPECT_FALSE(k.contains("response_format"));
  EXPECT_FALSE(k.contains("max_completion_tokens"));
  EXPECT_FALSE(k.contains("temperature"));
}

TEST(WireTest, RequestWithoutCandidatesIsRejected) {
  EXPECT_EQ(BuildRequestBody(Request(0, true), Config()).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(WireTest, AcceptsValidAnswersInTolerableWrappings) {
  const ChoiceRequest r = Request(3, true);
  EXPECT_EQ(*ParseChoiceContent(R"({"choice": 2})", r), Choice::Index(2));
  EXPECT_EQ(*ParseChoiceContent("  \n{\"choice\":0}\n ", r), Choice::Index(0));
  EXPECT_EQ(*ParseChoiceContent("```json\n{\"choice\": 1}\n```", r),
            Choice::Index(1));
  EXPECT_EQ(*ParseChoiceContent("```\n{\"choice\": \"none\"}\n```\n", r),
            Choice::None());
}

TEST(WireTest, RejectsAnythingOutsideTheEnumAsUnavailable) {
  const ChoiceRequest r = Request(3, false);
  for (const char* bad :
       {"", "1", "the second one", R"({"choice": 3})", R"({"choice": -1})",
        R"({"choice": "1"})", R"({"choice": 1.0})", R"({"choice": true})",
        R"({"choice": "none"})", R"({"choice": 1, "why": "x"})",
        R"({"answer": 1})", R"([{"choice": 1}])", "```json\n{\"choice\": \n```",
        R"({"choice": 99999999999999999999})"}) {
    auto got = ParseChoiceContent(bad, r);
    EXPECT_EQ(got.status().code(), StatusCode::kUnavailable) << bad;
  }
}

TEST(WireTest, ParsesCompletionEnvelopes) {
  const ChoiceRequest r = Request(2, false);
  const json ok = {
      {"choices",
       {{{"index", 0},
         {"message", {{"role", "assistant"}, {"content", "{\"choice\": 1}"}}},
         {"finish_reason", "stop"}}}}};
  EXPECT_EQ(*ParseCompletion(ok.dump(), r), Choice::Index(1));

  json cut = ok;
  cut["choices"][0]["finish_reason"] = "length";
  json refusal = ok;
  refusal["choices"][0]["message"] = {{"role", "assistant"},
                                      {"content", nullptr},
                                      {"refusal", "I can't help with that"}};
  for (const std::string& bad :
       {std::string("<html>502</html>"), std::string("{\"choices\": []}"),
        std::string("{\"choices\": [{}]}"), std::string("[1,2]"),
        std::string("{\"choices\": [{\"message\": {\"content\": 5}}]}"),
        cut.dump(), refusal.dump(), ok.dump().substr(0, 40)}) {
    EXPECT_EQ(ParseCompletion(bad, r).status().code(), StatusCode::kUnavailable)
        << bad;
  }
  EXPECT_NE(
      ParseCompletion(refusal.dump(), r).status().message().find("refused"),
      std::string::npos);
}

TEST(WireTest, DescribesErrorBodiesBriefly) {
  EXPECT_EQ(DescribeErrorBody(R"({"error": {"message": "model not found"}})"),
            "model not found");
  EXPECT_EQ(DescribeErrorBody(R"({"error": "overloaded"})"), "overloaded");
  EXPECT_EQ(DescribeErrorBody("  Bad\nGateway  "), "Bad Gateway");
  EXPECT_LE(DescribeErrorBody(std::string(5000, 'x')).size(), 210u);
}

}  // namespace
}  // namespace iom::vlm
