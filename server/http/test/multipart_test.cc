#include "server/http/multipart.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace iom::http {
namespace {

using ::testing::HasSubstr;

const char kType[] = "multipart/form-data; boundary=----X1";

std::string Body(const std::string& parts_text) {
  return parts_text + "------X1--\r\n";
}

TEST(MultipartTest, ParsesAFileAndAField) {
  const std::string jpeg("\xff\xd8\xff\xe0\r\n--not-a-boundary\0x", 25);
  std::string body = Body(
      "------X1\r\n"
      "Content-Disposition: form-data; name=\"image\"; filename=\"mug.jpg\"\r\n"
      "Content-Type: image/jpeg\r\n"
      "\r\n" +
      jpeg +
      "\r\n"
      "------X1\r\n"
      "content-disposition: form-data; name=task\r\n"
      "\r\n"
      "microwave\r\n");
  auto parts = ParseMultipart(kType, body);
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ((*parts)[0].name, "image");
  EXPECT_EQ((*parts)[0].filename, "mug.jpg");
  EXPECT_EQ((*parts)[0].content_type, "image/jpeg");
  EXPECT_EQ((*parts)[0].data, jpeg);
  EXPECT_EQ((*parts)[1].name, "task");
  EXPECT_EQ((*parts)[1].filename, "");
  EXPECT_EQ((*parts)[1].data, "microwave");
}

TEST(MultipartTest, BoundaryFromContentType) {
  EXPECT_EQ(*MultipartBoundary("multipart/form-data; boundary=abc"), "abc");
  EXPECT_EQ(*MultipartBoundary("Multipart/Form-Data;boundary=\"a b:c\""),
            "a b:c");
  EXPECT_EQ(*MultipartBoundary("multipart/form-data; charset=x; boundary=q"),
            "q");
  EXPECT_FALSE(MultipartBoundary("multipart/form-data").ok());
  EXPECT_FALSE(MultipartBoundary("multipart/form-data; boundary=").ok());
  EXPECT_FALSE(
      MultipartBoundary("multipart/form-data; boundary=" + std::string(71, 'a'))
          .ok());
  EXPECT_FALSE(MultipartBoundary("multipart/form-data; boundary=\"a \"").ok());
  EXPECT_FALSE(
      MultipartBoundary("multipart/form-data; boundary=a; boundary=b").ok());
  EXPECT_EQ(MultipartBoundary("application/json").status().code(),
            StatusCode::kUnsupportedMedia);
  EXPECT_TRUE(IsMultipartFormData(" multipart/form-data ; boundary=x"));
  EXPECT_FALSE(IsMultipartFormData("multipart/mixed; boundary=x"));
}

TEST(MultipartTest, EpilogueIsIgnoredButClosingBoundaryIsRequired) {
  const std::string part =
      "------X1\r\nContent-Disposition: form-data; name=a\r\n\r\nv\r\n";
  auto ok = ParseMultipart(kType, part + "------X1--\r\nepilogue junk");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ((*ok)[0].data, "v");
  auto missing = ParseMultipart(kType, part);
  EXPECT_THAT(missing.status().message(), HasSubstr("not terminated"));
}

TEST(MultipartTest, StrictErrors) {
  struct Case {
    std::string body;
    const char* message;
  };
  const std::string cd = "Content-Disposition: form-data; name=a\r\n";
  const Case kCases[] = {
      {"preamble\r\n------X1\r\n" + cd + "\r\nv\r\n------X1--",
       "does not start with the boundary"},
      {"------X1--\r\n", "no parts"},
      {"------X1junk\r\n" + cd + "\r\nv\r\n------X1--", "not followed by CRLF"},
      {"------X1\r\n\r\nv\r\n------X1--", "part 1 has no Content-Disposition"},
      {"------X1\r\nContent-Disposition: attachment; name=a\r\n\r\nv\r\n"
       "------X1--",
       "form-data; name"},
      {"------X1\r\nContent-Disposition: form-data; filename=f\r\n\r\nv\r\n"
       "------X1--",
       "form-data; name"},
      {"------X1\r\n" + cd + cd + "\r\nv\r\n------X1--", "two Content-Disp"},
      {"------X1\r\nno colon here\r\n\r\nv\r\n------X1--", "malformed header"},
      {"------X1\r\nContent-Disposition: form-data; name=\"a\r\n\r\nv\r\n"
       "------X1--",
       "unterminated quoted"},
      {"------X1\r\n" + cd, "headers are not terminated"},
      {"------X1\r\n" + cd + "\r\nv\r\n------X1\r\n" + cd + "\r\nw",
       "part 2 is not terminated"},
  };
  for (const Case& c : kCases) {
    auto parts = ParseMultipart(kType, c.body);
    ASSERT_FALSE(parts.ok()) << c.body;
    EXPECT_EQ(parts.status().code(), StatusCode::kInvalidArgument) << c.body;
    EXPECT_THAT(parts.status().message(), HasSubstr(c.message)) << c.body;
  }
}

TEST(MultipartTest, LimitsPartsAndHeaderBytes) {
  std::string body;
  for (int i = 0; i < 3; ++i) {
    body += "------X1\r\nContent-Disposition: form-data; name=p" +
            std::to_string(i) + "\r\n\r\nv\r\n";
  }
  body += "------X1--";
  EXPECT_TRUE(ParseMultipart(kType, body, {.max_parts = 3}).ok());
  EXPECT_THAT(ParseMultipart(kType, body, {.max_parts = 2}).status().message(),
              HasSubstr("more than 2 parts"));
  std::string fat =
      "------X1\r\nContent-Disposition: form-data; name=a\r\n"
      "X-Pad: " +
      std::string(200, 'p') + "\r\n\r\nv\r\n------X1--";
  EXPECT_THAT(ParseMultipart(kType, fat, {.max_part_header_bytes = 100})
                  .status()
                  .message(),
              HasSubstr("headers exceed 100 bytes"));
}

TEST(MultipartTest, RefusesTransferEncodedParts) {
  std::string body =
      "------X1\r\nContent-Disposition: form-data; name=a\r\n"
      "Content-Transfer-Encoding: base64\r\n\r\ndg==\r\n------X1--";
  EXPECT_EQ(ParseMultipart(kType, body).status().code(),
            StatusCode::kUnsupportedMedia);
}

TEST(MultipartTest, SurvivesNearBoundaryNoiseAndTruncations) {
  // Every prefix of a valid body must fail cleanly, never crash.
  std::string body = Body(
      "------X1\r\nContent-Disposition: form-data; name=\"image\"; "
      "filename=\"a\"\r\n\r\n\r\n------X\r\nab------X1--\r\n");
  ASSERT_TRUE(ParseMultipart(kType, body).ok());
  for (size_t n = 0; n + 1 < body.size(); ++n) {
    (void)ParseMultipart(kType, std::string_view(body).substr(0, n));
  }
}

}  // namespace
}  // namespace iom::http
