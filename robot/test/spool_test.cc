// The spool on its own: encounters survive a round trip through the disk
// with every field, keys of any spelling map to files and back, temp files
// and strangers are ignored, rejects are set aside, and post results are
// classified.
#include "robot/spool.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "robot/test/robot_fixture.h"

namespace iom::robot {
namespace {

using testing::RobotTest;

client::EncounterRequest Sample(const std::string& key) {
  client::EncounterRequest r;
  r.task = "microwave";
  r.robot_id = "r7";
  r.recall_id = 41;
  r.object_key = "tag-9";
  r.idempotency_key = key;
  r.first_frame = std::string("\xFF\xD8\xFF\x00 binary \x01", 13);
  r.frames = {"frame-a", std::string("\x00\xFF", 2)};
  r.operations = {{"open-door", client::Outcome::kFailed},
                  {"release-latch", client::Outcome::kUnknown},
                  {"open-door", client::Outcome::kSucceeded}};
  r.actions = {{0.5, -1.0}};
  r.success = true;
  r.conditioned_on = std::vector<std::string>{"open-door"};
  return r;
}

void ExpectSame(const client::EncounterRequest& a,
                const client::EncounterRequest& b) {
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.robot_id, b.robot_id);
  EXPECT_EQ(a.recall_id, b.recall_id);
  EXPECT_EQ(a.instance_id, b.instance_id);
  EXPECT_EQ(a.object_key, b.object_key);
  EXPECT_EQ(a.idempotency_key, b.idempotency_key);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(a.frames, b.frames);
  ASSERT_EQ(a.operations.size(), b.operations.size());
  for (size_t i = 0; i < a.operations.size(); ++i) {
    EXPECT_EQ(a.operations[i].op, b.operations[i].op);
    EXPECT_EQ(a.operations[i].outcome, b.operations[i].outcome);
  }
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.conditioned_on, b.conditioned_on);
}

class RobotSpoolTest : public RobotTest {};

TEST_F(RobotSpoolTest, RoundTripsEveryField) {
  auto spool = Spool::Open(Path("spool"));
  ASSERT_TRUE(spool.ok()) << spool.status().ToString();
  const client::EncounterRequest sent = Sample("r7-20260101T000000Z-1");
  ASSERT_TRUE((*spool)->Put(sent).ok());
  auto pending = (*spool)->Pending();
  ASSERT_TRUE(pending.ok());
  ASSERT_EQ(*pending, std::vector<std::string>{"r7-20260101T000000Z-1"});
  auto back = (*spool)->Get("r7-20260101T000000Z-1");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSame(sent, *back);
  ASSERT_TRUE((*spool)->Remove("r7-20260101T000000Z-1").ok());
  EXPECT_TRUE((*spool)->Pending()->empty());
  EXPECT_TRUE((*spool)->Remove("r7-20260101T000000Z-1").ok());  // idempotent
}

TEST_F(RobotSpoolTest, KeysOfAnySpellingAndStrangers) {
  auto spool = Spool::Open(Path("spool"));
  ASSERT_TRUE(spool.ok());
  for (const std::string key : {"a/b c", ".hidden", "%41", "plain-1"}) {
    ASSERT_TRUE((*spool)->Put(Sample(key)).ok()) << key;
  }
  testing::WriteFile(Path("spool/.tmp-123-0-x.encounter.json"), "partial");
  testing::WriteFile(Path("spool/notes.txt"), "mine");
  auto pending = (*spool)->Pending();
  ASSERT_TRUE(pending.ok());
  std::vector<std::string> keys = *pending;
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys,
            (std::vector<std::string>{"%41", ".hidden", "a/b c", "plain-1"}));
  for (const std::string& key : keys) {
    auto back = (*spool)->Get(key);
    ASSERT_TRUE(back.ok()) << key;
    EXPECT_EQ(back->idempotency_key, key);
  }
  client::EncounterRequest keyless = Sample("x");
  keyless.idempotency_key.reset();
  EXPECT_FALSE((*spool)->Put(keyless).ok());
  EXPECT_FALSE((*spool)->Put(Sample(std::string(300, 'k'))).ok());
}

TEST_F(RobotSpoolTest, RejectSetsAsideWithTheReason) {
  auto spool = Spool::Open(Path("spool"));
  ASSERT_TRUE(spool.ok());
  ASSERT_TRUE((*spool)->Put(Sample("k1")).ok());
  ASSERT_TRUE((*spool)->Reject("k1", "unprocessable (422): op").ok());
  EXPECT_TRUE((*spool)->Pending()->empty());
  EXPECT_TRUE(
      std::filesystem::exists(Path("spool/rejected/k1.encounter.json")));
  EXPECT_TRUE(std::filesystem::exists(Path("spool/rejected/k1.reason.txt")));
}

TEST_F(RobotSpoolTest, MalformedFilesDoNotDecode) {
  EXPECT_FALSE(Spool::Decode("").ok());
  EXPECT_FALSE(Spool::Decode(R"({"format": "other", "request": {}})").ok());
  EXPECT_FALSE(
      Spool::Decode(R"({"format": "iom-robot-spool/1", "request": {}})").ok());
  EXPECT_FALSE(Spool::Decode(
                   R"({"format": "iom-robot-spool/1", "request": {"task": "m",
                   "operations": [], "success": true, "first_frame": "@@"}})")
                   .ok());
}

// Spool files written before the codec was shared (iom-robot-spool/1):
// the text of main's Spool::Encode (commit 226931d) for Sample() and for a
// request without frames. A robot upgraded with encounters still spooled
// must post them.
constexpr char kV1Sample[] =
    R"({"format":"iom-robot-spool/1","request":{"actions":[[0.5,-1.0]],)"
    R"("conditioned_on":["open-door"],"first_frame":"/9j/ACBiaW5hcnkgAQ==",)"
    R"("frames":["ZnJhbWUtYQ==","AP8="],)"
    R"("idempotency_key":"r7-20260101T000000Z-1","object_key":"tag-9",)"
    R"("operations":[{"op":"open-door","outcome":"failed"},)"
    R"({"op":"release-latch","outcome":"unknown"},)"
    R"({"op":"open-door","outcome":"succeeded"}],"recall_id":41,)"
    R"("robot_id":"r7","success":true,"task":"microwave"}})";
constexpr char kV1Minimal[] =
    R"({"format":"iom-robot-spool/1","request":{"actions":[],)"
    R"("first_frame":"","frames":[],"idempotency_key":"k-min",)"
    R"("instance_id":3,"operations":[],"robot_id":"","success":false,)"
    R"("task":"microwave"}})";

TEST_F(RobotSpoolTest, LoadsFilesOfTheFirstFormat) {
  auto spool = Spool::Open(Path("spool"));
  ASSERT_TRUE(spool.ok());
  testing::WriteFile(Path("spool/r7-20260101T000000Z-1.encounter.json"),
                     kV1Sample);
  testing::WriteFile(Path("spool/k-min.encounter.json"), kV1Minimal);
  EXPECT_EQ((*spool)->Pending()->size(), 2u);
  auto sample = (*spool)->Get("r7-20260101T000000Z-1");
  ASSERT_TRUE(sample.ok()) << sample.status().ToString();
  ExpectSame(Sample("r7-20260101T000000Z-1"), *sample);
  auto minimal = (*spool)->Get("k-min");
  ASSERT_TRUE(minimal.ok()) << minimal.status().ToString();
  client::EncounterRequest expected;
  expected.task = "microwave";
  expected.instance_id = 3;
  expected.idempotency_key = "k-min";
  ExpectSame(expected, *minimal);
  EXPECT_FALSE(minimal->qr);
  EXPECT_FALSE(minimal->first_frame_region);
  EXPECT_TRUE(minimal->frame_regions.empty());
}

TEST_F(RobotSpoolTest, KeepsRegionsAndQrModeInTheWireBody) {
  client::EncounterRequest sent = Sample("k-regions");
  client::Region box;
  box.box = client::Region::Box{1, 2, 30, 40};
  sent.first_frame_region = box;
  client::Region mask;
  mask.mask_png = std::string("\x89PNG\r\n\x1a\n mask", 13);
  sent.frame_regions = {std::nullopt, mask};
  sent.qr = client::QrMode::kNever;
  const std::string text = Spool::Encode(sent);
  const nlohmann::json doc = nlohmann::json::parse(text);
  EXPECT_EQ(doc["format"], "iom-robot-spool/2");
  EXPECT_EQ(doc["request"]["first_frame"]["data"], "/9j/ACBiaW5hcnkgAQ==");
  EXPECT_EQ(doc["request"]["first_frame"]["region"]["box"]["width"], 30);
  EXPECT_EQ(doc["request"]["qr"], "never");
  auto back = Spool::Decode(text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSame(sent, *back);
  ASSERT_TRUE(back->first_frame_region && back->first_frame_region->box);
  EXPECT_EQ(back->first_frame_region->box->x, 1);
  EXPECT_EQ(back->first_frame_region->box->height, 40);
  ASSERT_EQ(back->frame_regions.size(), 2u);
  EXPECT_FALSE(back->frame_regions[0]);
  ASSERT_TRUE(back->frame_regions[1]);
  EXPECT_EQ(back->frame_regions[1]->mask_png, mask.mask_png);
  EXPECT_EQ(back->qr, client::QrMode::kNever);
}

TEST(RobotSpoolClassifyTest, OnlyRefusalsAreRejected) {
  for (int status : {400, 409, 413, 415, 422}) {
    client::Error e;
    e.http_status = status;
    EXPECT_EQ(ClassifyPost(client::Result<client::EncounterResult>(e)),
              PostFate::kReject)
        << status;
  }
  for (int status : {0, 401, 403, 404, 429, 500, 503, 504, 507}) {
    client::Error e;
    e.http_status = status;
    EXPECT_EQ(ClassifyPost(client::Result<client::EncounterResult>(e)),
              PostFate::kKeep)
        << status;
  }
  EXPECT_EQ(ClassifyPost(client::EncounterResult{}), PostFate::kDelivered);
}

TEST(RobotEncounterKeyTest, PlainUniqueAndNamedForTheRobot) {
  const std::string a = NewEncounterKey("arm 7/left");
  const std::string b = NewEncounterKey("arm 7/left");
  EXPECT_NE(a, b);
  EXPECT_EQ(a.rfind("arm_7_left-", 0), 0u) << a;
  EXPECT_EQ(NewEncounterKey("").rfind("robot-", 0), 0u);
}

}  // namespace
}  // namespace iom::robot
