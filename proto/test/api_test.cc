#include "proto/api.h"

#include <gtest/gtest.h>

#include "proto/base64.h"
#include "proto/encounter_codec.h"
#include "proto/json_util.h"

namespace iom {
namespace {

using json = nlohmann::json;

TEST(Base64Test, RoundTripsEveryTailLength) {
  for (std::string s : {"", "a", "ab", "abc", "abcd", "\xff\x00\x10"}) {
    StatusOr<std::string> back = Base64Decode(Base64Encode(s));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, s);
  }
  EXPECT_EQ(Base64Encode("hello"), "aGVsbG8=");
  EXPECT_EQ(*Base64Decode("aGVsbG8"), "hello");     // unpadded
  EXPECT_EQ(*Base64Decode("aGVs\nbG8="), "hello");  // wrapped
  EXPECT_EQ(*Base64Decode("data:image/png;base64,aGVsbG8="), "hello");
}

TEST(Base64Test, RejectsMalformedInput) {
  for (const char* bad :
       {"a", "aGVsbG8=x", "a$==", "aGVsbG9=", "====", "data:image/png,aGVs"}) {
    EXPECT_EQ(Base64Decode(bad).status().code(), StatusCode::kInvalidArgument)
        << bad;
  }
}

TEST(JsonUtilTest, BoundsDepthAndReportsOffsets) {
  EXPECT_TRUE(ParseJsonBounded("[[[1]]]", 3).ok());
  StatusOr<json> deep =
      ParseJsonBounded(std::string(100, '[') + std::string(100, ']'), 32);
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.status().message().find("deeper"), std::string::npos);
  StatusOr<json> bad = ParseJsonBounded("{\"a\": tru}");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("byte"), std::string::npos);
  EXPECT_FALSE(ParseJsonBounded("\"\xff\xfe\"").ok());  // invalid UTF-8
}

TEST(JsonUtilTest, RefusesDuplicateKeysInAnyObject) {
  StatusOr<json> dup = ParseJsonBounded(R"({"a":1,"a":2})");
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.status().message().find("duplicate key 'a'"),
            std::string::npos);
  EXPECT_FALSE(ParseJsonBounded(R"({"x":[{"op":"a","op":"b"}]})").ok());
  // The same key in sibling or nested objects is fine.
  EXPECT_TRUE(ParseJsonBounded(R"({"a":{"a":1},"b":[{"a":1},{"a":2}]})").ok());
}

json Encounter() {
  return {{"task", "microwave"},
          {"first_frame", {{"data", Base64Encode("\xff\xd8 jpeg")}}},
          {"operations",
           {{{"op", "open-door"}, {"outcome", "failed"}},
            {{"op", "release-latch"}, {"outcome", "succeeded"}}}},
          {"success", true}};
}

TEST(ApiTest, ParsesAnEncounter) {
  StatusOr<EncounterRequest> req = ParseEncounterRequest(Encounter(), {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  EXPECT_EQ(req->first_frame, "\xff\xd8 jpeg");
  ASSERT_EQ(req->operations.size(), 2u);
  EXPECT_EQ(req->operations[0].outcome, Outcome::kFailed);
  EXPECT_TRUE(req->success);
}

TEST(ApiTest, ImageMayBeAPlainBase64String) {
  json body = {{"task", "door"}, {"image", Base64Encode("png bytes")}};
  StatusOr<RecallRequest> req = ParseRecallRequest(body, {});
  ASSERT_TRUE(req.ok());
  EXPECT_EQ(req->image, "png bytes");
}

TEST(ApiTest, RejectsBadShapesNamingTheField) {
  struct Case {
    std::function<void(json&)> mutate;
    StatusCode code;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("success"); }, StatusCode::kInvalidArgument,
       "success"},
      {[](json& j) { j["success"] = "yes"; }, StatusCode::kInvalidArgument,
       "success"},
      {[](json& j) { j.erase("first_frame"); }, StatusCode::kInvalidArgument,
       "first_frame"},
      {[](json& j) { j["first_frame"] = 12; }, StatusCode::kInvalidArgument,
       "first_frame"},
      {[](json& j) { j["first_frame"] = "!!!"; }, StatusCode::kInvalidArgument,
       "first_frame"},
      {[](json& j) { j["operations"][0]["outcome"] = "maybe"; },
       StatusCode::kInvalidArgument, "operations[0].outcome"},
      {[](json& j) { j["operations"][1] = "open-door"; },
       StatusCode::kInvalidArgument, "operations[1]"},
      {[](json& j) { j["recall_id"] = -3; }, StatusCode::kInvalidArgument,
       "recall_id"},
      {[](json& j) { j["recall_id"] = 1e300; }, StatusCode::kInvalidArgument,
       "recall_id"},
      {[](json& j) {
         j["actions"] = {{1.0, "x"}};
       },
       StatusCode::kInvalidArgument, "actions[0]"},
      {[](json& j) { j["tsak"] = "microwave"; }, StatusCode::kInvalidArgument,
       "body.tsak"},
      {[](json& j) {
         j["frames"] = json::array();
         for (int i = 0; i < 40; ++i) j["frames"].push_back("aGk=");
       },
       StatusCode::kPayloadTooLarge, "frames"},
      {[](json& j) { j["task"] = std::string(300, 'x'); },
       StatusCode::kInvalidArgument, "task"},
  };
  for (const Case& c : cases) {
    json body = Encounter();
    c.mutate(body);
    StatusOr<EncounterRequest> req = ParseEncounterRequest(body, {});
    ASSERT_FALSE(req.ok()) << c.field;
    EXPECT_EQ(req.status().code(), c.code) << req.status().ToString();
    EXPECT_EQ(req.status().message().rfind(c.field, 0), 0u)
        << "want prefix " << c.field << ", got " << req.status().message();
  }
}

TEST(ApiTest, EncounterBodyLeavesImagesOut) {
  StatusOr<EncounterRequest> req = ParseEncounterRequest(Encounter(), {});
  ASSERT_TRUE(req.ok());
  const json stored = EncounterBodyJson(*req);
  EXPECT_FALSE(stored.contains("first_frame"));
  EXPECT_EQ(stored["operations"][0]["outcome"], "failed");
}

json Box(double x, double y, double w, double h) {
  return {{"box", {{"x", x}, {"y", y}, {"width", w}, {"height", h}}}};
}

TEST(ApiTest, RecallCarriesRegionsFramesAndQr) {
  json body = {{"task", "door"},
               {"image", {{"data", Base64Encode("a")}}},
               {"region", Box(1.5, 2, 10, 20.2)},
               {"images",
                {Base64Encode("b"),
                 {{"data", Base64Encode("c")}, {"region", Box(0, 0, 4, 4)}}}},
               {"qr", "never"}};
  StatusOr<RecallRequest> req = ParseRecallRequest(body, {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  ASSERT_TRUE(req->region && req->region->box);
  // Fractional boxes widen to the whole pixels they touch.
  EXPECT_EQ(req->region->box->x, 1);
  EXPECT_EQ(req->region->box->width, 11);
  EXPECT_EQ(req->region->box->height, 21);
  ASSERT_EQ(req->images.size(), 2u);
  EXPECT_EQ(req->images[0].bytes, "b");
  EXPECT_FALSE(req->images[0].region);
  EXPECT_TRUE(req->images[1].region);
  EXPECT_EQ(req->qr, QrMode::kNever);
}

TEST(ApiTest, RecallImagesAloneAndTheFrameLimit) {
  json body = {{"task", "door"}, {"images", {Base64Encode("a")}}};
  StatusOr<RecallRequest> req = ParseRecallRequest(body, {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  EXPECT_EQ(req->image, "a");
  EXPECT_TRUE(req->images.empty());
  body["image"] = Base64Encode("x");
  body["images"] = {Base64Encode("a"), Base64Encode("b"), Base64Encode("c")};
  StatusOr<RecallRequest> over = ParseRecallRequest(body, {});
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.status().code(), StatusCode::kPayloadTooLarge);
  EXPECT_EQ(over.status().message().rfind("images", 0), 0u);
  RequestLimits more;
  more.max_recall_frames = 4;
  EXPECT_TRUE(ParseRecallRequest(body, more).ok());
}

// A multipart recall's file parts arrive as bytes and stay bytes; the
// checks are the JSON body's.
TEST(ApiTest, RecallFormTakesRawBytesWithTheBodysChecks) {
  RecallForm form;
  form.fields = {
      {"task", "door"},
      {"region", {{"box", {{"x", 1}, {"y", 2}, {"width", 3}, {"height", 4}}}}}};
  form.image = std::string("\xff\xd8 raw", 6);
  form.images = {"second"};
  StatusOr<RecallRequest> req = ParseRecallForm(form, {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  EXPECT_EQ(req->image, std::string("\xff\xd8 raw", 6));
  ASSERT_TRUE(req->region && req->region->box);
  EXPECT_EQ(req->region->box->width, 3);
  ASSERT_EQ(req->images.size(), 1u);
  EXPECT_EQ(req->images[0].bytes, "second");

  RecallForm alone;
  alone.fields = {{"task", "door"}};
  alone.images = {"a"};
  req = ParseRecallForm(alone, {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  EXPECT_EQ(req->image, "a");
  EXPECT_TRUE(req->images.empty());

  RecallForm over = form;
  over.images = {"a", "b", "c"};
  EXPECT_EQ(ParseRecallForm(over, {}).status().code(),
            StatusCode::kPayloadTooLarge);
  RecallForm empty = alone;
  empty.image = "";
  EXPECT_EQ(ParseRecallForm(empty, {}).status().message(),
            "image: empty image");
  RecallForm stray;
  stray.fields = {
      {"task", "door"}, {"object_key", "k"}, {"region", form.fields["region"]}};
  EXPECT_EQ(ParseRecallForm(stray, {}).status().message(),
            "region: no image to apply it to");
  RecallForm nothing;
  nothing.fields = {{"task", "door"}};
  EXPECT_EQ(ParseRecallForm(nothing, {}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ApiTest, IdempotencyHeaderIsTheKeyUnlessTheBodyHasOne) {
  StatusOr<EncounterRequest> req = ParseEncounterRequest(Encounter(), {});
  ASSERT_TRUE(req.ok());
  ASSERT_TRUE(ApplyIdempotencyHeader("from-header", {}, *req).ok());
  EXPECT_EQ(req->idempotency_key, "from-header");
  json body = Encounter();
  body["idempotency_key"] = "from-body";
  req = ParseEncounterRequest(body, {});
  ASSERT_TRUE(req.ok());
  ASSERT_TRUE(ApplyIdempotencyHeader("from-header", {}, *req).ok());
  EXPECT_EQ(req->idempotency_key, "from-body");
  req = ParseEncounterRequest(Encounter(), {});
  ASSERT_TRUE(req.ok());
  const Status long_key =
      ApplyIdempotencyHeader(std::string(300, 'k'), {}, *req);
  EXPECT_EQ(long_key.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(long_key.message().rfind("idempotency_key", 0), 0u);
}

TEST(ApiTest, StoredEncounterReadsBackWhatTheBodyKeeps) {
  json body = Encounter();
  body["conditioned_on"] = {"open-door"};
  body["actions"] = {{0.5, 1.0}};
  StatusOr<EncounterRequest> req = ParseEncounterRequest(body, {});
  ASSERT_TRUE(req.ok());
  StatusOr<StoredEncounter> back =
      ParseStoredEncounter(EncounterBodyJson(*req).dump());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->operations, req->operations);
  EXPECT_EQ(back->actions, req->actions);
  EXPECT_EQ(back->conditioned_on, req->conditioned_on);
  EXPECT_EQ(ParseStoredEncounter("not json").status().code(),
            StatusCode::kFailedPrecondition);
}

// The operations of a body the daemon wrote, as the distill job and the
// client read them: lenient about outcomes a newer daemon may name.
TEST(ApiTest, StoredOperationsReadUnknownOutcomesAsUnknown) {
  const json ops = json::parse(
      R"([{"op":"a","outcome":"failed"},{"op":"b","outcome":"partly"},)"
      R"({"op":"c"},{"op":"d","outcome":null}])");
  EXPECT_EQ(codec::DecodeOperations(ops),
            (std::vector<ExecutedOp>{{"a", Outcome::kFailed},
                                     {"b", Outcome::kUnknown},
                                     {"c", Outcome::kUnknown},
                                     {"d", Outcome::kUnknown}}));
  EXPECT_TRUE(codec::DecodeOperations(json()).empty());
  EXPECT_THROW(
      codec::DecodeOperations(json::parse(R"([{"outcome":"failed"}])")),
      json::exception);
  EXPECT_EQ(
      ParseStoredEncounter(R"({"operations":[{"outcome":1}]})").status().code(),
      StatusCode::kFailedPrecondition);
}

TEST(ApiTest, BadRegionsNameTheField) {
  const std::string jpeg = Base64Encode("\xff\xd8 jpeg");
  struct Case {
    json region;
    std::string field;
  };
  const std::vector<Case> cases = {
      {Box(0, 0, 0, 5), "region.box.width"},
      {Box(0, 0, 5, -1), "region.box.height"},
      {Box(-1, 0, 5, 5), "region.box.x"},
      {json{{"box", {{"x", 0}, {"y", 0}, {"width", 3}}}}, "region.box.height"},
      {json{{"box", {{"x", "0"}, {"y", 0}, {"width", 3}, {"height", 3}}}},
       "region.box.x"},
      {json{{"mask", {{"data", jpeg}}}}, "region.mask"},
      {json{{"mask", "!!"}}, "region.mask"},
      {json{{"box", nullptr}}, "region"},
      {json{{"box", Box(0, 0, 1, 1)["box"]}, {"mask", jpeg}}, "region"},
      {json{{"circle", 3}}, "region.circle"},
      {json("box"), "region"},
  };
  for (const Case& c : cases) {
    json body = {{"task", "door"}, {"image", jpeg}, {"region", c.region}};
    StatusOr<RecallRequest> req = ParseRecallRequest(body, {});
    ASSERT_FALSE(req.ok()) << c.region.dump();
    EXPECT_EQ(req.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(req.status().message().rfind(c.field, 0), 0u)
        << "want prefix " << c.field << ", got " << req.status().message();
  }
  json encounter = Encounter();
  encounter["frames"] = {{{"data", jpeg}, {"region", Box(0, 0, 0, 1)}}};
  StatusOr<EncounterRequest> e = ParseEncounterRequest(encounter, {});
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().message().rfind("frames[0].region.box.width", 0), 0u)
      << e.status().message();
  encounter = Encounter();
  encounter["qr"] = "sometimes";
  EXPECT_EQ(
      ParseEncounterRequest(encounter, {}).status().message().rfind("qr", 0),
      0u);
}

TEST(ApiTest, EncounterRegionsAreStoredByFrame) {
  json body = Encounter();
  body["region"] = Box(1, 2, 3, 4);
  body["frames"] = {
      Base64Encode("f1"),
      {{"data", Base64Encode("f2")}, {"region", Box(0, 0, 2, 2)}}};
  body["qr"] = "always";
  StatusOr<EncounterRequest> req = ParseEncounterRequest(body, {});
  ASSERT_TRUE(req.ok()) << req.status().ToString();
  ASSERT_TRUE(req->first_frame_region);
  ASSERT_EQ(req->frame_regions.size(), 2u);
  const json stored = EncounterBodyJson(*req);
  ASSERT_EQ(stored["frame_regions"].size(), 3u);
  EXPECT_EQ(stored["frame_regions"][0]["box"]["x"], 1);
  EXPECT_TRUE(stored["frame_regions"][1].is_null());
  EXPECT_EQ(stored["qr"], "always");
  StatusOr<FrameRegion> back =
      ParseRegion(stored["frame_regions"][2], "region", {});
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->box->width, 2);
  // A region at the top level and in first_frame is one too many.
  body["first_frame"]["region"] = Box(0, 0, 1, 1);
  EXPECT_FALSE(ParseEncounterRequest(body, {}).ok());
}

TEST(ApiTest, ProcedureOverride) {
  EXPECT_EQ(*ParseProcedureOverride({{"procedure", {"open-door"}}}, {}),
            Procedure{"open-door"});
  EXPECT_FALSE(ParseProcedureOverride({{"procedure", json::array()}}, {}).ok());
  EXPECT_FALSE(ParseProcedureOverride({{"procedure", "open-door"}}, {}).ok());
}

}  // namespace
}  // namespace iom
