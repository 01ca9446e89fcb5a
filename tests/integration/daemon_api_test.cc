// iomd's REST API end to end: the real binary on loopback, raw HTTP.
#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

TEST_F(DaemonTest, TryOnceThenOptimalOverHttp) {
  StartDaemon();
  Reply probe = Post(
      "/v1/recall", {{"task", "microwave"}, {"image", Image(SceneJpeg(7, 0))}});
  ASSERT_EQ(probe.status, 200) << probe.raw;
  EXPECT_FALSE(probe.body["hit"]);
  EXPECT_EQ(probe.body["kind"], "probe");
  EXPECT_EQ(probe.body["procedure"], json({"open-door"}));

  Reply posted = Post("/v1/encounters",
                      {{"task", "microwave"},
                       {"recall_id", probe.body["recall_id"]},
                       {"first_frame", Image(SceneJpeg(7, 0))},
                       {"frames", {Image(SceneJpeg(7, 1))}},
                       {"operations", Ops({{"open-door", "failed"},
                                           {"release-latch", "succeeded"},
                                           {"open-door", "succeeded"}})},
                       {"actions", {{0.1, 0.2}, {0.3, 0.4}}},
                       {"success", true}});
  ASSERT_EQ(posted.status, 201) << posted.raw;
  EXPECT_EQ(posted.body["distillation"], "done");
  const int64_t instance = posted.body["instance_id"];
  const int64_t encounter = posted.body["encounter_id"];
  bool has_location = false;
  for (const auto& [k, v] : posted.headers) {
    if (k == "Location")
      has_location = v == "/v1/encounters/" + std::to_string(encounter);
  }
  EXPECT_TRUE(has_location);

  Reply recalled = Post(
      "/v1/recall", {{"task", "microwave"}, {"image", Image(SceneJpeg(7, 2))}});
  ASSERT_EQ(recalled.status, 200);
  EXPECT_TRUE(recalled.body["hit"]) << recalled.raw;
  EXPECT_EQ(recalled.body["instance_id"], instance);
  EXPECT_EQ(recalled.body["kind"], "recalled");
  EXPECT_EQ(recalled.body["procedure"], json({"release-latch", "open-door"}));
  EXPECT_FALSE(recalled.body["candidates"].empty());

  Reply inst = Send("GET", "/v1/instances/" + std::to_string(instance));
  ASSERT_EQ(inst.status, 200);
  EXPECT_EQ(inst.body["procedures"]["microwave"]["procedure"],
            json({"release-latch", "open-door"}));
  EXPECT_EQ(inst.body["encounters"], 1);
  Reply enc = Send("GET", "/v1/encounters/" + std::to_string(encounter));
  ASSERT_EQ(enc.status, 200);
  EXPECT_EQ(enc.body["frame_count"], 2);
  EXPECT_EQ(enc.body["distillation"], "done");
  Reply history =
      Send("GET", "/v1/instances/" + std::to_string(instance) + "/history");
  ASSERT_EQ(history.status, 200);
  EXPECT_EQ(history.body["data"].size(), 1u);
  auto image = client_->Get(
      ("/v1/instances/" + std::to_string(instance) + "/image").c_str());
  ASSERT_TRUE(image);
  EXPECT_EQ(image->status, 200);
  EXPECT_EQ(image->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(static_cast<unsigned char>(image->body[0]), 0xFF);
}

TEST_F(DaemonTest, MultipartRecallForCurlUsers) {
  StartDaemon();
  httplib::MultipartFormDataItems items = {
      {"task", "door", "", ""},
      {"image", SceneJpeg(3, 0), "frame.jpg", "image/jpeg"}};
  auto res = client_->Post("/v1/recall", items);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(json::parse(res->body)["kind"], "probe");
}

TEST_F(DaemonTest, ListsInstancesPageByPage) {
  StartDaemon();
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(Post("/v1/encounters",
                   {{"task", "cabinet"},
                    {"object_key", "cab-" + std::to_string(i)},
                    {"operations", Ops({{"pull-drawer", "succeeded"}})},
                    {"success", true}})
                  .status,
              201);
  }
  std::vector<int64_t> seen;
  std::string path = "/v1/instances?task=cabinet&limit=2";
  for (int page = 0; page < 5; ++page) {
    Reply r = Send("GET", path);
    ASSERT_EQ(r.status, 200) << r.raw;
    for (const json& i : r.body["data"]) seen.push_back(i["instance_id"]);
    if (r.body["next_cursor"].is_null()) break;
    path = "/v1/instances?task=cabinet&limit=2&cursor=" +
           r.body["next_cursor"].get<std::string>();
  }
  EXPECT_EQ(seen.size(), 5u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(Send("GET", "/v1/instances?task=microwave").body["data"].size(),
            0u);
}

TEST_F(DaemonTest, EveryErrorCodeHasTheJsonBody) {
  StartDaemon({"--max-body-mb", "1"});
  struct Case {
    std::string what;
    Reply reply;
    int status;
    std::string code;
  };
  Post("/v1/encounters",
       {{"task", "microwave"}, {"object_key", "a"}, {"success", false}});
  Post("/v1/encounters",
       {{"task", "microwave"}, {"object_key", "b"}, {"success", false}});
  std::vector<Case> cases;
  cases.push_back({"malformed JSON", Send("POST", "/v1/recall", "{\"task\":"),
                   400, "invalid_argument"});
  cases.push_back(
      {"unknown instance", Send("GET", "/v1/instances/999"), 404, "not_found"});
  cases.push_back(
      {"unknown route", Send("GET", "/v1/nothing"), 404, "not_found"});
  cases.push_back({"object_key names another instance",
                   Post("/v1/encounters", {{"task", "microwave"},
                                           {"instance_id", 1},
                                           {"object_key", "b"},
                                           {"success", true}}),
                   409, "conflict"});
  cases.push_back({"body over the cap",
                   Send("POST", "/v1/recall", std::string(2 << 20, ' ')), 413,
                   "payload_too_large"});
  cases.push_back({"not JSON",
                   Send("POST", "/v1/recall", "task=door",
                        {{"Content-Type", "text/plain"}}),
                   415, "unsupported_media_type"});
  cases.push_back(
      {"not an image",
       Post("/v1/recall", {{"task", "door"}, {"image", Image("GIF89a....")}}),
       415, "unsupported_media_type"});
  cases.push_back(
      {"op not in the task",
       Post("/v1/encounters", {{"task", "door"},
                               {"object_key", "d"},
                               {"operations", Ops({{"open-latch", "failed"}})},
                               {"success", false}}),
       422, "unprocessable"});
  cases.push_back(
      {"unknown task",
       Post("/v1/recall", {{"task", "toaster"}, {"object_key", "t"}}), 422,
       "unprocessable"});
  for (const Case& c : cases) {
    EXPECT_EQ(c.reply.status, c.status) << c.what << ": " << c.reply.raw;
    ASSERT_TRUE(c.reply.body.contains("error"))
        << c.what << ": " << c.reply.raw;
    EXPECT_EQ(c.reply.body["error"]["code"], c.code) << c.what;
    EXPECT_FALSE(c.reply.body["error"]["message"].get<std::string>().empty());
    std::string request_id;
    for (const auto& [k, v] : c.reply.headers) {
      if (k == "X-Request-ID") request_id = v;
    }
    EXPECT_EQ(c.reply.body["error"]["request_id"], request_id) << c.what;
  }
  // None of the rejected requests changed anything.
  EXPECT_EQ(Send("GET", "/v1/instances").body["data"].size(), 2u);
}

TEST_F(DaemonTest, AuthOnAndOff) {
  StartDaemon({}, {{"IOM_TOKENS",
                    "dash:read:read-token-1,robot:write:write-token-2,"
                    "ops:admin:admin-token-3"}});
  auto bearer = [](const std::string& t) {
    return httplib::Headers{{"Authorization", "Bearer " + t}};
  };
  EXPECT_EQ(Send("GET", "/healthz").status, 200);
  EXPECT_EQ(Send("GET", "/readyz").status, 200);
  Reply anonymous = Send("GET", "/v1/tasks");
  EXPECT_EQ(anonymous.status, 401);
  EXPECT_EQ(anonymous.body["error"]["code"], "unauthenticated");
  EXPECT_EQ(Send("GET", "/v1/tasks", "", bearer("wrong")).status, 401);
  EXPECT_EQ(Send("GET", "/v1/tasks", "", bearer("read-token-1")).status, 200);
  const json recall = {{"task", "door"}, {"object_key", "x"}};
  EXPECT_EQ(Post("/v1/recall", recall, bearer("read-token-1")).status, 403);
  EXPECT_EQ(Post("/v1/recall", recall, bearer("write-token-2")).status, 200);
  Reply made = Post("/v1/encounters",
                    {{"task", "door"}, {"object_key", "x"}, {"success", false}},
                    bearer("write-token-2"));
  ASSERT_EQ(made.status, 201);
  const std::string path =
      "/v1/instances/" + std::to_string(made.body["instance_id"].get<int>());
  EXPECT_EQ(Send("DELETE", path, "", bearer("write-token-2")).status, 403);
  EXPECT_EQ(Send("DELETE", path, "", bearer("admin-token-3")).status, 204);
  // Tokens never reach the log.
  EXPECT_EQ(daemon_->Log().find("write-token-2"), std::string::npos);
}

TEST_F(DaemonTest, SelfCorrectionOverHttp) {
  StartDaemon();
  const json first = {{"task", "door"},
                      {"object_key", "front-door"},
                      {"operations", Ops({{"turn-clockwise", "succeeded"},
                                          {"open-door", "succeeded"}})},
                      {"success", true}};
  ASSERT_EQ(Post("/v1/encounters", first).status, 201);
  Reply recall =
      Post("/v1/recall", {{"task", "door"}, {"object_key", "front-door"}});
  ASSERT_EQ(recall.body["procedure"], json({"turn-clockwise", "open-door"}));
  // Someone swapped the handle: the recalled procedure now needs retries.
  Reply contradicted =
      Post("/v1/encounters",
           {{"task", "door"},
            {"object_key", "front-door"},
            {"recall_id", recall.body["recall_id"]},
            {"operations", Ops({{"turn-clockwise", "failed"},
                                {"turn-clockwise", "failed"},
                                {"turn-counterclockwise", "succeeded"},
                                {"open-door", "succeeded"}})},
            {"success", true}});
  ASSERT_EQ(contradicted.status, 201) << contradicted.raw;
  EXPECT_TRUE(contradicted.body["self_correction"]["replaced"]);
  EXPECT_EQ(Post("/v1/recall", {{"task", "door"}, {"object_key", "front-door"}})
                .body["procedure"],
            json({"turn-counterclockwise", "open-door"}));
  Reply history = Send(
      "GET", "/v1/instances/" +
                 std::to_string(contradicted.body["instance_id"].get<int>()) +
                 "/history");
  ASSERT_EQ(history.body["data"].size(), 2u);
  EXPECT_NE(history.body["data"][1]["reason"].get<std::string>().find(
                "self-correction"),
            std::string::npos);
}

TEST_F(DaemonTest, TasksOverridesAndDeletion) {
  StartDaemon();
  Reply tasks = Send("GET", "/v1/tasks");
  ASSERT_EQ(tasks.status, 200);
  EXPECT_EQ(tasks.body["data"].size(), 10u);
  Reply mw = Send("GET", "/v1/tasks/microwave");
  ASSERT_EQ(mw.status, 200);
  json oven = mw.body;
  oven.erase("hidden_states");
  oven["name"] = "oven";
  EXPECT_EQ(Send("PUT", "/v1/tasks/oven", oven.dump()).status, 200);
  json broken = oven;
  broken["goal"] = {{"opne", true}};
  Reply rejected = Send("PUT", "/v1/tasks/oven", broken.dump());
  EXPECT_EQ(rejected.status, 422);
  EXPECT_NE(
      rejected.body["error"]["message"].get<std::string>().find("goal.opne"),
      std::string::npos);

  Reply made =
      Post("/v1/encounters",
           {{"task", "oven"}, {"object_key", "o"}, {"success", false}});
  const std::string inst =
      "/v1/instances/" + std::to_string(made.body["instance_id"].get<int>());
  EXPECT_EQ(Send("PUT", inst + "/procedures/oven",
                 json({{"procedure", {"open-door", "kick"}}}).dump())
                .status,
            422);
  Reply set =
      Send("PUT", inst + "/procedures/oven",
           json({{"procedure", {"release-latch", "open-door"}}}).dump());
  ASSERT_EQ(set.status, 200) << set.raw;
  EXPECT_EQ(set.body["source"], "manual");
  EXPECT_EQ(Post("/v1/recall", {{"task", "oven"}, {"object_key", "o"}})
                .body["procedure"],
            json({"release-latch", "open-door"}));
  EXPECT_EQ(Send("DELETE", inst).status, 204);
  EXPECT_EQ(Send("GET", inst).status, 404);
  EXPECT_FALSE(
      Post("/v1/recall", {{"task", "oven"}, {"object_key", "o"}}).body["hit"]);
}

TEST_F(DaemonTest, IdempotentEncounterPost) {
  StartDaemon();
  const json body = {{"task", "lamp"},
                     {"object_key", "l"},
                     {"operations", Ops({{"press-switch", "succeeded"}})},
                     {"success", true}};
  Reply a = Post("/v1/encounters", body, {{"Idempotency-Key", "r1-0001"}});
  Reply b = Post("/v1/encounters", body, {{"Idempotency-Key", "r1-0001"}});
  EXPECT_EQ(a.status, 201);
  EXPECT_EQ(b.status, 200);
  EXPECT_EQ(a.body["encounter_id"], b.body["encounter_id"]);
  EXPECT_TRUE(b.body["replayed"]);
}

TEST_F(DaemonTest, ProbesVersionAndMetrics) {
  StartDaemon();
  EXPECT_EQ(Send("GET", "/v1/version").body["api"], "v1");
  Post("/v1/recall", {{"task", "door"}, {"object_key", "m"}});
  auto metrics = client_->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200);
  EXPECT_NE(metrics->body.find("iom_recalls_total{result=\"miss\"} 1"),
            std::string::npos)
      << metrics->body;
  EXPECT_NE(metrics->body.find("iom_http_requests_total"), std::string::npos);
  EXPECT_NE(metrics->body.find("iom_db_size_bytes"), std::string::npos);
}

}  // namespace
}  // namespace iom::testing
