#include <gtest/gtest.h>

#include "server/vlm/vlm_config.h"

namespace iom::vlm {
namespace {

VlmConfig Valid() {
  VlmConfig c;
  c.base_url = "http://127.0.0.1:8000/v1";
  c.model = "qwen2.5-vl";
  return c;
}

TEST(VlmConfigTest, DefaultsValidate) { EXPECT_TRUE(Valid().Validate().ok()); }

TEST(VlmConfigTest, RejectsBadFields) {
  auto expect_bad = [](auto mutate) {
    VlmConfig c = Valid();
    mutate(c);
    EXPECT_EQ(c.Validate().code(), StatusCode::kInvalidArgument);
  };
  expect_bad([](VlmConfig& c) { c.base_url = "ftp://x"; });
  expect_bad([](VlmConfig& c) { c.model.clear(); });
  expect_bad([](VlmConfig& c) { c.api_key = "sk-abc\r\nX-Evil: 1"; });
  expect_bad([](VlmConfig& c) { c.request_timeout_ms = 0; });
  expect_bad([](VlmConfig& c) { c.max_retries = -1; });
  expect_bad([](VlmConfig& c) { c.backoff_max_ms = 1; });
  expect_bad([](VlmConfig& c) { c.max_concurrency = 0; });
  expect_bad([](VlmConfig& c) { c.max_response_bytes = 10; });
  expect_bad([](VlmConfig& c) { c.breaker_failure_threshold = 0; });
  expect_bad([](VlmConfig& c) { c.extra_body_json = "[1]"; });
  expect_bad([](VlmConfig& c) { c.extra_body_json = "{"; });
}

TEST(VlmConfigTest, ToStringNeverShowsSecrets) {
  VlmConfig c = Valid();
  c.api_key = "sk-very-secret-key";
  c.base_url = "https://user:hunter2@vlm.example/v1";
  const std::string s = c.ToString();
  EXPECT_EQ(s.find("sk-very-secret-key"), std::string::npos) << s;
  EXPECT_EQ(s.find("hunter2"), std::string::npos) << s;
  EXPECT_NE(s.find("api_key=<set>"), std::string::npos) << s;
  EXPECT_NE(s.find("vlm.example/v1"), std::string::npos) << s;
  c.api_key.clear();
  EXPECT_NE(c.ToString().find("api_key=<unset>"), std::string::npos);
}

TEST(VlmConfigTest, ResponseFormatNamesRoundTrip) {
  for (auto f : {ResponseFormat::kJsonSchema, ResponseFormat::kJsonObject,
                 ResponseFormat::kNone}) {
    auto parsed = ParseResponseFormat(ResponseFormatName(f));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, f);
  }
  EXPECT_FALSE(ParseResponseFormat("xml").ok());
}

}  // namespace
}  // namespace iom::vlm
