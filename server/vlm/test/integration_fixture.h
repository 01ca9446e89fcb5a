// Shared fixture of the VLM client integration tests: one real mock VLM
// process per test suite (reset before each test), clients configured for
// it, and small test images and prompts.
#ifndef IOM_SERVER_VLM_TEST_INTEGRATION_FIXTURE_H_
#define IOM_SERVER_VLM_TEST_INTEGRATION_FIXTURE_H_

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "proto/clock.h"
#include "server/vlm/client.h"
#include "server/vlm/curl_transport.h"
#include "server/vlm/prompt_builder.h"
#include "server/vlm/test/mock_process.h"
#include "server/vlm/test/test_images.h"

namespace iom::vlm::testing {

// The microwave encounter of the paper's Fig. 1: the door resisted, the
// robot released the latch and opened it. The answer is candidate 1.
inline DistillationInput LatchedMicrowave() {
  DistillationInput in;
  in.instruction = "open the microwave";
  in.candidates = {{"open-door"}, {"release-latch", "open-door"}};
  in.hints = "If the door resists the first pull, the latch was engaged.";
  in.operations = {{"open-door", Outcome::kUnknown},
                   {"release-latch", Outcome::kUnknown},
                   {"open-door", Outcome::kUnknown}};
  in.actions = {{0.1, 0.2}, {0.3, 0.4}, {0.5, 0.6}};
  for (int i = 0; i < 10; ++i) in.frames.push_back(ColourJpeg(200, 80, 10 * i));
  return in;
}

inline ChoiceRequest DistillRequest(
    const DistillationInput& in = LatchedMicrowave()) {
  auto req = BuildDistillationRequest(in, PromptLimits{});
  EXPECT_TRUE(req.ok()) << req.status().ToString();
  return req.ok() ? *req : ChoiceRequest{};
}

class VlmIntegrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    mock_ = MockVlmProcess::Start({}, &error).release();
    ASSERT_NE(mock_, nullptr) << error;
  }
  static void TearDownTestSuite() {
    delete mock_;
    mock_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(mock_, nullptr);
    ASSERT_TRUE(mock_->Reset());
  }

  // Short backoffs, no proxy (the environment's must not catch loopback), a
  // breaker that stays out of the way unless a test wants it.
  static VlmConfig Config() {
    VlmConfig c;
    c.base_url = mock_->base_url();
    c.model = "mock-model";
    c.proxy = "";
    c.connect_timeout_ms = 2000;
    c.request_timeout_ms = 10000;
    c.max_retries = 2;
    c.backoff_initial_ms = 10;
    c.backoff_max_ms = 40;
    c.breaker_failure_threshold = 1000;
    return c;
  }

  static std::unique_ptr<VlmClient> Client(
      VlmConfig config, const Clock& clock = SystemClock::Get(),
      VlmClient::SleepFn sleep = nullptr) {
    auto client =
        VlmClient::Create(std::move(config), std::make_unique<CurlTransport>(4),
                          clock, std::move(sleep));
    EXPECT_TRUE(client.ok()) << client.status().ToString();
    return client.ok() ? std::move(client).value() : nullptr;
  }

  static int64_t In(int64_t ms) { return SystemClock::Get().NowMs() + ms; }
  static int64_t MockStat(const std::string& name) {
    return mock_->Stats().value(name, int64_t{-1});
  }

  static inline MockVlmProcess* mock_ = nullptr;
};

}  // namespace iom::vlm::testing

#endif  // IOM_SERVER_VLM_TEST_INTEGRATION_FIXTURE_H_
