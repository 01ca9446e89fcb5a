// Regions of a frame (issue 11, part 6) and the per-request QR mode,
// through a real iomd: a robot that already located its target sends the
// box or the mask; a bad region is a 400 naming the field and stores
// nothing.
#include "tests/integration/views_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

json Box(int x, int y, int w, int h) {
  return {{"box", {{"x", x}, {"y", y}, {"width", w}, {"height", h}}}};
}

TEST_F(ViewsTest, ARegionTakesAClutteredRecallFromMissToHit) {
  StartDaemon();
  Reply posted =
      Post("/v1/encounters", Encounter(Coil("obj5__0"), {}, "clean"));
  ASSERT_EQ(posted.status, 201) << posted.raw;
  // The object where it stood, the robot's view now full of clutter.
  const std::string frame = CoilInClutter("obj5__10", 300, 200);
  Reply whole =
      Post("/v1/recall", {{"task", "microwave"}, {"image", Image(frame)}});
  ASSERT_EQ(whole.status, 200) << whole.raw;
  ASSERT_FALSE(whole.body["hit"]) << "the test needs clutter that hides it";
  Reply boxed = Post("/v1/recall", {{"task", "microwave"},
                                    {"image", Image(frame)},
                                    {"region", Box(300, 200, 128, 128)}});
  ASSERT_EQ(boxed.status, 200) << boxed.raw;
  EXPECT_TRUE(boxed.body["hit"]) << boxed.raw;
  EXPECT_EQ(boxed.body["instance_id"], posted.body["instance_id"]);
  json masked_image = Image(frame);
  masked_image["region"] = {
      {"mask", Image(MaskPng(640, 480, 300, 200, 128, 128))}};
  Reply masked = Post("/v1/recall",
                      {{"task", "microwave"}, {"image", masked_image}});
  ASSERT_EQ(masked.status, 200) << masked.raw;
  EXPECT_TRUE(masked.body["hit"]) << masked.raw;
}

TEST_F(ViewsTest, BadRegionsAre400NamingTheFieldAndStoreNothing) {
  StartDaemon();
  const std::string frame = Coil("obj5__0");  // 128x128
  struct Case {
    json region;
    std::string field;
  };
  const std::vector<Case> cases = {
      {Box(100, 0, 64, 64), "region.box.width"},
      {Box(0, 100, 64, 64), "region.box.height"},
      {Box(128, 0, 8, 8), "region.box.x"},
      {Box(0, 0, 0, 8), "region.box.width"},
      {Box(-4, 0, 8, 8), "region.box.x"},
      {{{"mask", Image(MaskPng(64, 64, 0, 0, 8, 8))}}, "region.mask"},
      {{{"mask", Image(SceneJpeg(1, 0, 128, 128))}}, "region.mask"},
      {{{"box", {{"x", 0}, {"y", 0}}}}, "region.box.width"},
  };
  for (const Case& c : cases) {
    Reply recall = Post("/v1/recall", {{"task", "microwave"},
                                       {"image", Image(frame)},
                                       {"region", c.region}});
    EXPECT_EQ(recall.status, 400) << c.region.dump() << " " << recall.raw;
    EXPECT_EQ(recall.body["error"]["code"], "invalid_argument");
    EXPECT_EQ(recall.body["error"]["message"].get<std::string>().rfind(
                  c.field, 0),
              0u)
        << recall.raw;
    json encounter = Encounter(frame, {}, "bad");
    encounter["region"] = c.region;
    Reply posted = Post("/v1/encounters", encounter);
    EXPECT_EQ(posted.status, 400) << posted.raw;
    EXPECT_EQ(posted.body["error"]["message"].get<std::string>().rfind(
                  c.field, 0),
              0u)
        << posted.raw;
  }
  json later = Encounter(frame, {frame}, "bad-later");
  later["frames"][0]["region"] = Box(0, 0, 129, 10);
  Reply posted = Post("/v1/encounters", later);
  EXPECT_EQ(posted.status, 400) << posted.raw;
  EXPECT_EQ(
      posted.body["error"]["message"].get<std::string>().rfind(
          "frames[0].region.box.width", 0),
      0u)
      << posted.raw;
  Reply images = Post("/v1/recall",
                      {{"task", "microwave"},
                       {"image", Image(frame)},
                       {"images", {{{"data", Base64Encode(frame)},
                                    {"region", Box(0, 0, 200, 10)}}}}});
  EXPECT_EQ(images.status, 400) << images.raw;
  EXPECT_EQ(images.body["error"]["message"].get<std::string>().rfind(
                "images[0].region.box.width", 0),
            0u)
      << images.raw;
  // Nothing was stored by any of them.
  Reply listed = Send("GET", "/v1/instances");
  EXPECT_EQ(listed.body["data"].size(), 0u) << listed.raw;
}

TEST_F(ViewsTest, QrModeIsChosenPerRequest) {
  StartDaemon();
  const std::string frame = Coil("obj5__0");
  for (const char* mode : {"never", "auto", "always"}) {
    Reply r = Post("/v1/recall", {{"task", "microwave"},
                                  {"image", Image(frame)},
                                  {"qr", mode}});
    EXPECT_EQ(r.status, 200) << mode << " " << r.raw;
  }
  Reply bad = Post("/v1/recall", {{"task", "microwave"},
                                  {"image", Image(frame)},
                                  {"qr", "sometimes"}});
  EXPECT_EQ(bad.status, 400) << bad.raw;
  EXPECT_EQ(bad.body["error"]["message"].get<std::string>().rfind("qr", 0),
            0u);
  json encounter = Encounter(frame, {}, "qr");
  encounter["qr"] = "never";
  EXPECT_EQ(Post("/v1/encounters", encounter).status, 201);
}

}  // namespace
}  // namespace iom::testing
