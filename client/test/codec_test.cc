// Unit tests of the client's wire codec, URL parsing and error mapping,
// against bodies captured from a real iomd.
#include "client/src/codec.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "client/src/transport.h"
#include "proto/api.h"
#include "proto/encounter_codec.h"

namespace iom::client::internal {
namespace {

using json = nlohmann::json;

TEST(Base64, MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode(std::string("\xff\xfe\x00", 3)), "//4A");
}

TEST(PercentEncode, KeepsOnlyUnreserved) {
  EXPECT_EQ(PercentEncode("coffee-machine_1.v~2"), "coffee-machine_1.v~2");
  EXPECT_EQ(PercentEncode("a b/c?d&e=f"), "a%20b%2Fc%3Fd%26e%3Df");
}

TEST(Encode, EncounterCarriesEveryFieldAndTheKey) {
  EncounterRequest r;
  r.task = "microwave";
  r.robot_id = "r1";
  r.recall_id = 4;
  r.first_frame = "foo";
  r.frames = {"fo"};
  r.operations = {{"open-door", Outcome::kFailed},
                  {"release-latch", Outcome::kSucceeded}};
  r.actions = {{0.5, 1}};
  r.success = true;
  r.conditioned_on = Procedure{"open-door"};
  const json body = json::parse(EncodeEncounterRequest(r, "k-1"));
  EXPECT_EQ(body["task"], "microwave");
  EXPECT_EQ(body["robot_id"], "r1");
  EXPECT_EQ(body["recall_id"], 4);
  EXPECT_FALSE(body.contains("instance_id"));
  EXPECT_EQ(body["first_frame"]["data"], "Zm9v");
  EXPECT_EQ(body["frames"][0]["data"], "Zm8=");
  EXPECT_EQ(body["operations"][0]["outcome"], "failed");
  EXPECT_EQ(body["operations"][1]["op"], "release-latch");
  EXPECT_EQ(body["actions"][0][0], 0.5);
  EXPECT_EQ(body["success"], true);
  EXPECT_EQ(body["conditioned_on"][0], "open-door");
  EXPECT_EQ(body["idempotency_key"], "k-1");
}

TEST(Encode, RecallOmitsAbsentImage) {
  RecallRequest r{"door", "", "", std::string("k")};
  const json body = json::parse(EncodeRecallRequest(r));
  EXPECT_FALSE(body.contains("image"));
  EXPECT_FALSE(body.contains("robot_id"));
  EXPECT_EQ(body["object_key"], "k");
}

// A request with every field, regions and QR mode included.
EncounterRequest FullEncounter() {
  EncounterRequest r;
  r.task = "microwave";
  r.robot_id = "r1";
  r.recall_id = 4;
  r.instance_id = 9;
  r.object_key = "tag";
  r.first_frame = "foo";
  Region box;
  box.box = Region::Box{1.5, 2, 30.25, 40};
  r.first_frame_region = box;
  r.frames = {"fo", "f"};
  Region mask;
  mask.mask_png = std::string("\x89PNG\r\n\x1a\n", 8);
  r.frame_regions = {std::nullopt, mask};
  r.operations = {{"open-door", Outcome::kFailed},
                  {"release-latch", Outcome::kSucceeded}};
  r.actions = {{0.5, 1}};
  r.success = true;
  r.conditioned_on = Procedure{"open-door"};
  r.qr = QrMode::kAlways;
  return r;
}

RecallRequest FullRecall() {
  const EncounterRequest e = FullEncounter();
  RecallRequest q;
  q.task = "door";
  q.image = "foo";
  q.region = e.first_frame_region;
  q.images = {RecallFrame{"fo", e.frame_regions[1]},
              RecallFrame{"f", std::nullopt}};
  q.robot_id = "r1";
  q.object_key = "tag";
  q.qr = QrMode::kNever;
  return q;
}

// The bytes the client's own encoder wrote before it used proto's codec
// (main at commit 226931d, for FullEncounter and FullRecall).
TEST(Encode, WireBytesAsBeforeTheSharedCodec) {
  EXPECT_EQ(
      EncodeEncounterRequest(FullEncounter(), "k-1"),
      R"({"actions":[[0.5,1.0]],"conditioned_on":["open-door"],)"
      R"("first_frame":{"data":"Zm9v","region":{"box":{"height":40.0,)"
      R"("width":30.25,"x":1.5,"y":2.0}}},"frames":[{"data":"Zm8="},)"
      R"({"data":"Zg==","region":{"mask":{"data":"iVBORw0KGgo="}}}],)"
      R"("idempotency_key":"k-1","instance_id":9,"object_key":"tag",)"
      R"("operations":[{"op":"open-door","outcome":"failed"},)"
      R"({"op":"release-latch","outcome":"succeeded"}],"qr":"always",)"
      R"("recall_id":4,"robot_id":"r1","success":true,"task":"microwave"})");
  EXPECT_EQ(
      EncodeRecallRequest(FullRecall()),
      R"({"image":{"data":"Zm9v","region":{"box":{"height":40.0,)"
      R"("width":30.25,"x":1.5,"y":2.0}}},"images":[{"data":"Zm8=",)"
      R"("region":{"mask":{"data":"iVBORw0KGgo="}}},{"data":"Zg=="}],)"
      R"("object_key":"tag","qr":"never","robot_id":"r1","task":"door"})");
}

// Client encode, iomd's parse, proto's encode: the same body. Boxes in
// whole pixels here, which the daemon keeps as they are.
TEST(Encode, RoundTripsThroughTheDaemonsParser) {
  EncounterRequest e = FullEncounter();
  e.first_frame_region->box = Region::Box{1, 2, 30, 40};
  const json sent = json::parse(EncodeEncounterRequest(e, "k-1"));
  StatusOr<::iom::EncounterRequest> parsed =
      ParseEncounterRequest(sent, RequestLimits{});
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(codec::EncodeEncounter(*parsed, parsed->idempotency_key), sent);

  RecallRequest q = FullRecall();
  q.region->box = Region::Box{1, 2, 30, 40};
  const json recall = json::parse(EncodeRecallRequest(q));
  StatusOr<::iom::RecallRequest> parsed_recall =
      ParseRecallRequest(recall, RequestLimits{});
  ASSERT_TRUE(parsed_recall.ok()) << parsed_recall.status().ToString();
  EXPECT_EQ(codec::EncodeRecall(*parsed_recall), recall);
}

TEST(Decode, RecallHitFromARealAnswer) {
  const std::string body =
      R"({"ambiguous":false,"candidates":[{"instance_id":1,"score":0.99}],)"
      R"("confidence":0.99,"hit":true,"instance_id":1,)"
      R"("key_source":"appearance","kind":"recalled",)"
      R"("procedure":["release-latch","open-door"],"reason":"hit",)"
      R"("recall_id":2,"task":"microwave","verifier":{"used":"vlm"}})";
  Result<RecallResult> r = DecodeRecallResult(body);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->recall_id, 2);
  EXPECT_TRUE(r->hit);
  EXPECT_EQ(r->instance_id, 1);
  EXPECT_EQ(r->procedure, (Procedure{"release-latch", "open-door"}));
  ASSERT_EQ(r->candidates.size(), 1u);
  EXPECT_DOUBLE_EQ(r->candidates[0].score, 0.99);
  EXPECT_EQ(r->raw_json, body);  // unmodelled fields stay reachable
}

TEST(Decode, RecallMissHasNoInstance) {
  Result<RecallResult> r = DecodeRecallResult(
      R"({"recall_id":1,"hit":false,"instance_id":null,"kind":"probe",)"
      R"("procedure":["open-door"],"candidates":[]})");
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->instance_id.has_value());
  EXPECT_EQ(r->kind, "probe");
}

TEST(Decode, EncounterWithSelfCorrection) {
  Result<EncounterResult> r = DecodeEncounterResult(
      R"({"encounter_id":3,"instance_id":1,"created_instance":false,)"
      R"("distillation":"done","procedure":["open-door"],"detail":"d",)"
      R"("self_correction":{"previous":["release-latch","open-door"],)"
      R"("replaced":true,"reason":"redundant"},"ambiguous":false})");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_TRUE(r->self_correction.has_value());
  EXPECT_TRUE(r->self_correction->replaced);
  EXPECT_EQ(r->self_correction->previous.size(), 2u);
  EXPECT_FALSE(r->replayed);
}

TEST(Decode, InstanceWithProcedures) {
  Result<Instance> r = DecodeInstance(
      R"({"instance_id":1,"label":null,"encounters":2,"key_views":1,)"
      R"("procedures":{"microwave":{"procedure":["open-door"],)"
      R"("recalled":["open-door"],"source":"rule","version":1,)"
      R"("state":{"start":{"latched":false}}}},"recent_encounters":[2,1],)"
      R"("explicit_keys":[{"kind":"qr","value":"A1"}],"ambiguous":false})");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->procedures.count("microwave"), 1u);
  EXPECT_EQ(r->procedures["microwave"].source, "rule");
  EXPECT_EQ(
      json::parse(r->procedures["microwave"].state_json)["start"]["latched"],
      false);
  EXPECT_EQ(r->explicit_keys[0].value, "A1");
  EXPECT_EQ(r->recent_encounters, (std::vector<int64_t>{2, 1}));
}

TEST(Decode, MissingOrMistypedRequiredFieldIsInvalidResponse) {
  Result<RecallResult> missing = DecodeRecallResult(R"({"hit":true})");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "invalid_response");
  EXPECT_NE(missing.error().message.find("recall_id"), std::string::npos);
  Result<InstancePage> typed =
      DecodeInstancePage(R"({"data":[{"instance_id":"x"}]})");
  ASSERT_FALSE(typed.ok());
  EXPECT_EQ(typed.error().code, "invalid_response");
  EXPECT_FALSE(DecodeVersionInfo("not json").ok());
  EXPECT_FALSE(DecodeTaskList("[1]").ok());
}

TEST(ErrorFromAnswer, ReadsTheDaemonsErrorBody) {
  HttpAnswer a{422,
               R"({"error":{"code":"unprocessable","message":"no op 'fly'",)"
               R"("request_id":"abc"}})",
               "application/json", ""};
  Error e = ErrorFromAnswer(a);
  EXPECT_EQ(e.code, "unprocessable");
  EXPECT_EQ(e.http_status, 422);
  EXPECT_EQ(e.message, "no op 'fly'");
  EXPECT_EQ(e.request_id, "abc");
  EXPECT_FALSE(e.retryable);
  EXPECT_FALSE(e.transport_failure());
}

TEST(ErrorFromAnswer, DerivesACodeForForeignBodies) {
  Error e = ErrorFromAnswer({503, "<html>busy</html>", "text/html", "rid"});
  EXPECT_EQ(e.code, "unavailable");
  EXPECT_TRUE(e.retryable);
  EXPECT_EQ(e.request_id, "rid");
  EXPECT_NE(e.message.find("busy"), std::string::npos);
  EXPECT_EQ(ErrorFromAnswer({502, "", "", ""}).code, "unavailable");
  EXPECT_EQ(ErrorFromAnswer({418, "", "", ""}).code, "unknown");
}

TEST(RetryAfter, SecondsAndHttpDates) {
  EXPECT_EQ(ParseRetryAfter("2"), std::chrono::milliseconds(2000));
  EXPECT_EQ(ParseRetryAfter("0"), std::chrono::milliseconds(0));
  EXPECT_EQ(ParseRetryAfter("Wed, 21 Oct 2015 07:28:00 GMT"),
            std::chrono::milliseconds(0));  // in the past: at once
  EXPECT_FALSE(ParseRetryAfter("").has_value());
  EXPECT_FALSE(ParseRetryAfter("soon").has_value());
  EXPECT_FALSE(ParseRetryAfter("-1").has_value());
}

TEST(BaseUrl, SplitsHostAndPrefix) {
  Result<BaseUrl> plain = ParseBaseUrl("http://127.0.0.1:8080");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->scheme_host_port, "http://127.0.0.1:8080");
  EXPECT_EQ(plain->prefix, "");
  Result<BaseUrl> proxied = ParseBaseUrl("https://mem.lab/iom/");
  ASSERT_TRUE(proxied.ok());
  EXPECT_EQ(proxied->scheme_host_port, "https://mem.lab");
  EXPECT_EQ(proxied->prefix, "/iom");
  EXPECT_TRUE(ParseBaseUrl("http://[::1]:9").ok());
  for (const char* bad : {"127.0.0.1:8080", "ftp://h", "http://", "http://h:0",
                          "http://h:99999", "http://h h"}) {
    Result<BaseUrl> r = ParseBaseUrl(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().code, "invalid_argument");
  }
}

TEST(Client, BadBaseUrlFailsEveryCallWithoutSending) {
  Client client("localhost:8080");
  Result<ProbeStatus> r = client.Health();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "invalid_argument");
  EXPECT_EQ(r.error().http_status, 0);
  EXPECT_FALSE(r.error().transport_failure());
}

}  // namespace
}  // namespace iom::client::internal
