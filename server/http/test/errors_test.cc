#include "server/http/errors.h"

#include <gtest/gtest.h>

#include "nlohmann/json.hpp"
#include "server/http/request_id.h"

namespace iom::http {
namespace {

TEST(ErrorsTest, EveryCodeMapsToItsHttpStatus) {
  const std::pair<StatusCode, int> kExpected[] = {
      {StatusCode::kOk, 200},
      {StatusCode::kInvalidArgument, 400},
      {StatusCode::kUnauthenticated, 401},
      {StatusCode::kPermissionDenied, 403},
      {StatusCode::kNotFound, 404},
      {StatusCode::kConflict, 409},
      {StatusCode::kFailedPrecondition, 409},
      {StatusCode::kLengthRequired, 411},
      {StatusCode::kPayloadTooLarge, 413},
      {StatusCode::kUnsupportedMedia, 415},
      {StatusCode::kUnprocessable, 422},
      {StatusCode::kResourceExhausted, 503},
      {StatusCode::kUnavailable, 503},
      {StatusCode::kDeadlineExceeded, 504},
      {StatusCode::kStorageFull, 507},
      {StatusCode::kDataLoss, 500},
      {StatusCode::kInternal, 500},
  };
  for (const auto& [code, http] : kExpected) {
    EXPECT_EQ(HttpStatusFor(code), http) << StatusCodeName(code);
    // Round trip for the codes that own their HTTP status.
    if (http != 200 && http != 409 && http != 500 && http != 503) {
      EXPECT_EQ(CodeForHttpStatus(http), code) << http;
    }
  }
  EXPECT_EQ(CodeForHttpStatus(405), StatusCode::kNotFound);
  EXPECT_EQ(CodeForHttpStatus(429), StatusCode::kResourceExhausted);
  EXPECT_EQ(CodeForHttpStatus(431), StatusCode::kPayloadTooLarge);
  EXPECT_EQ(CodeForHttpStatus(408), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(CodeForHttpStatus(418), StatusCode::kInvalidArgument);
  EXPECT_EQ(CodeForHttpStatus(502), StatusCode::kInternal);
}

TEST(ErrorsTest, ErrorResponseHasTheJsonShapeAndRetryAfter) {
  HttpResponse r =
      ErrorResponse(Status(StatusCode::kUnavailable, "db busy"), "req-1", 0, 3);
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(r.content_type, "application/json");
  auto body = nlohmann::json::parse(r.body);
  EXPECT_EQ(body["error"]["code"], "unavailable");
  EXPECT_EQ(body["error"]["message"], "db busy");
  EXPECT_EQ(body["error"]["request_id"], "req-1");
  ASSERT_EQ(r.headers.size(), 1u);
  EXPECT_EQ(r.headers[0].first, "Retry-After");
  EXPECT_EQ(r.headers[0].second, "3");

  HttpResponse limited = ErrorResponse(
      Status(StatusCode::kResourceExhausted, "slow down"), "r", 429, 7);
  EXPECT_EQ(limited.status, 429);
  EXPECT_EQ(limited.headers.at(0).second, "7");

  HttpResponse plain = HttpResponse::Error(NotFound("no such instance"), "x");
  EXPECT_EQ(plain.status, 404);
  EXPECT_TRUE(plain.headers.empty());
}

TEST(ErrorsTest, InvalidUtf8InMessagesDoesNotThrow) {
  std::string body;
  EXPECT_NO_THROW(body = ErrorBody(StatusCode::kInvalidArgument,
                                   "bad byte \xff here", "id"));
  EXPECT_TRUE(nlohmann::json::accept(body));
  HttpResponse r;
  EXPECT_NO_THROW(r = HttpResponse::Json(200, {{"k", "\xc3"}}));
  EXPECT_TRUE(nlohmann::json::accept(r.body));
}

TEST(RequestIdTest, EchoesSaneIdsAndGeneratesOtherwise) {
  EXPECT_EQ(ChooseRequestId("abc-DEF_1.2"), "abc-DEF_1.2");
  const std::string too_long(65, 'a');
  for (std::optional<std::string_view> bad :
       {std::optional<std::string_view>(), std::optional<std::string_view>(""),
        std::optional<std::string_view>("has space"),
        std::optional<std::string_view>("inj\r\nX: y"),
        std::optional<std::string_view>(too_long)}) {
    std::string id = ChooseRequestId(bad);
    EXPECT_EQ(id.size(), 32u);
    EXPECT_TRUE(IsValidRequestId(id));
  }
  EXPECT_TRUE(IsValidRequestId(std::string(64, 'z')));
  EXPECT_NE(GenerateRequestId(), GenerateRequestId());
}

}  // namespace
}  // namespace iom::http
