// Encounter ingest (issue 11, part 5), through a real iomd: the frames an
// answer does not need are keyed by a durable job after the 201. Held in
// the queue (--key-view-hold-ms) so that the kill certainly comes before
// the job ran, the job survives kill -9 and runs after the restart.
#include "tests/integration/views_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

TEST_F(ViewsTest, AcknowledgedFramesAreKeyedAfterAKillBeforeTheirJobRan) {
  StartDaemon({"--key-view-hold-ms=3600000"});
  RegisterGallery();
  Reply front = Post("/v1/encounters", Encounter(Coil("obj14__0"), {}, "f"));
  ASSERT_EQ(front.status, 201) << front.raw;
  const int64_t instance = front.body["instance_id"];
  json body = Encounter(
      Coil("obj14__0"),
      {Coil("obj14__90"), Coil("obj14__180"), Coil("obj14__270")}, "round");
  body["instance_id"] = instance;
  Reply posted = Post("/v1/encounters", body);
  ASSERT_EQ(posted.status, 201) << posted.raw;
  EXPECT_EQ(posted.body["key_views_pending"], 4);
  const int64_t encounter = posted.body["encounter_id"];
  // Acknowledged, and its job not run: queued, the side unknown.
  Reply before = Send("GET", "/v1/encounters/" + std::to_string(encounter));
  EXPECT_EQ(before.body["key_view_job"]["state"], "queued") << before.raw;
  EXPECT_EQ(Send("GET", "/v1/instances/" + std::to_string(instance))
                .body["key_views"],
            1);
  EXPECT_FALSE(RecallJpegs({Coil("obj14__185")}).body["hit"]);

  daemon_->Kill();
  StartDaemon();  // the same data dir, without the hold
  EXPECT_GE(WaitForKeyViews(encounter, instance), 3) << daemon_->Log();
  Reply side = RecallJpegs({Coil("obj14__185")});
  EXPECT_TRUE(side.body["hit"]) << side.raw;
  EXPECT_EQ(side.body["instance_id"], instance);
}

}  // namespace
}  // namespace iom::testing
