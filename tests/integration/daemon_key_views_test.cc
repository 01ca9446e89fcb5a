// Key views from the whole encounter and multi-frame recall (issue 11,
// parts 3 and 5), through a real iomd: the frames an answer does not need
// are keyed after the 201 by a durable job, survive restarts and kill -9,
// and let an instance seen from several sides be recalled from any of them.
#include "tests/integration/views_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

// obj14 turned round on the turntable: the first frame shows its front;
// the later frames of the same encounter its sides and back.
const std::vector<std::string> kSides = {"obj14__90", "obj14__180",
                                         "obj14__270"};
constexpr char kFront[] = "obj14__0";
// Seen from an angle only the second frame covered.
constexpr char kNearSide[] = "obj14__185";

TEST_F(ViewsTest, LaterFramesBecomeKeyViewsThatSurviveARestart) {
  StartDaemon();
  RegisterGallery();
  // Only the front is known: the side is not recognised from it.
  Reply first = Post("/v1/encounters", Encounter(Coil(kFront), {}, "front"));
  ASSERT_EQ(first.status, 201) << first.raw;
  const int64_t instance = first.body["instance_id"];
  Reply side = RecallJpegs({Coil(kNearSide)});
  ASSERT_EQ(side.status, 200) << side.raw;
  ASSERT_FALSE(side.body["hit"]) << "the test needs a side the front misses";

  std::vector<std::string> frames;
  for (const std::string& name : kSides) frames.push_back(Coil(name));
  json body = Encounter(Coil(kFront), frames, "round");
  body["instance_id"] = instance;
  Reply posted = Post("/v1/encounters", body);
  ASSERT_EQ(posted.status, 201) << posted.raw;
  // The instance was named, so the answer needed no frame at all.
  EXPECT_EQ(posted.body["key_views_pending"], 4);
  const int views = WaitForKeyViews(posted.body["encounter_id"], instance);
  EXPECT_GE(views, 3) << daemon_->Log();

  Restart();
  Reply recalled = RecallJpegs({Coil(kNearSide)});
  ASSERT_EQ(recalled.status, 200) << recalled.raw;
  EXPECT_TRUE(recalled.body["hit"]) << recalled.raw;
  EXPECT_EQ(recalled.body["instance_id"], instance);
  EXPECT_EQ(recalled.body["procedure"], json({"release-latch", "open-door"}));
}

TEST_F(ViewsTest, MultiFrameRecallUsesEveryFrameOfTheApproach) {
  StartDaemon();
  RegisterGallery();
  Reply posted = Post("/v1/encounters", Encounter(Coil(kFront), {}, "front"));
  ASSERT_EQ(posted.status, 201) << posted.raw;
  Restart();
  // The last frame alone shows a side the memory has not seen; an earlier
  // frame of the same approach still showed the front.
  Reply last = RecallJpegs({Coil(kNearSide)});
  ASSERT_FALSE(last.body["hit"]) << last.raw;
  Reply approach = RecallJpegs({Coil(kNearSide), Coil("obj14__10")});
  ASSERT_EQ(approach.status, 200) << approach.raw;
  EXPECT_TRUE(approach.body["hit"]) << approach.raw;
  EXPECT_EQ(approach.body["instance_id"], posted.body["instance_id"]);
  EXPECT_EQ(approach.body["frames"], 2);
  // Multipart: repeated "images" file parts.
  httplib::MultipartFormDataItems form = {
      {"task", "microwave", "", ""},
      {"image", Coil(kNearSide), "side.png", "image/png"},
      {"images", Coil("obj14__10"), "front.png", "image/png"}};
  auto res = client_->Post("/v1/recall", form);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_TRUE(json::parse(res->body)["hit"]) << res->body;
}

TEST_F(ViewsTest, TooManyRecallFramesAreRefused) {
  StartDaemon();
  const std::string frame = Coil(kFront);
  Reply over = RecallJpegs({frame, frame, frame, frame});
  EXPECT_EQ(over.status, 413) << over.raw;
  EXPECT_EQ(over.body["error"]["code"], "payload_too_large");
  EXPECT_EQ(over.body["error"]["message"].get<std::string>().rfind("images", 0),
            0u)
      << over.raw;
  EXPECT_EQ(RecallJpegs({frame, frame, frame}).status, 200);
  ASSERT_EQ(daemon_->Stop(), 0);
  StartDaemon({"--max-recall-frames=4"});
  EXPECT_EQ(RecallJpegs({frame, frame, frame, frame}).status, 200);
}

TEST_F(ViewsTest, KillAfterTheAnswerLosesNoFrameViews) {
  StartDaemon();
  std::vector<std::pair<int64_t, int64_t>> posted;  // encounter, instance
  // Several encounters back to back, then kill -9 at once: the jobs of
  // most are still queued when the process dies.
  const std::vector<std::string> objects = {"obj1", "obj5", "obj7", "obj14"};
  for (const std::string& obj : objects) {
    const std::vector<std::string> frames = {Coil(obj + "__90"),
                                             Coil(obj + "__180")};
    json body = Encounter(Coil(obj + "__0"), frames, "kill-" + obj);
    body["object_key"] = obj;
    Reply r = Post("/v1/encounters", body);
    ASSERT_EQ(r.status, 201) << r.raw;
    EXPECT_GT(r.body["key_views_pending"], 0);
    posted.emplace_back(r.body["encounter_id"], r.body["instance_id"]);
  }
  daemon_->Kill();
  ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
  client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
  for (const auto& [encounter, instance] : posted) {
    EXPECT_GE(WaitForKeyViews(encounter, instance), 2)
        << "encounter " << encounter << "\n"
        << daemon_->Log();
  }
  // The side views are searchable after the crash too.
  Reply recalled = RecallJpegs({Coil(kNearSide)});
  EXPECT_TRUE(recalled.body["hit"]) << recalled.raw;
  EXPECT_EQ(recalled.body["instance_id"], posted[3].second);
}

}  // namespace
}  // namespace iom::testing
