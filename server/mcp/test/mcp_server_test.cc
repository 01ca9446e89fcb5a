// The MCP endpoint's transport and methods over a real memory service (a
// real SQLite file, the real recognizer, the built-in task catalog): what
// each kind of bad input answers, and that tools reach the memory.
#include "server/mcp/mcp_server.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "proto/catalog.h"
#include "server/store/sqlite_store.h"

namespace iom::mcp {
namespace {

using json = nlohmann::json;

class McpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("iom_mcp_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    store_ = *store::SqliteStore::Open({.path = (dir_ / "iom.db").string()});
    for (Task& t : *BuiltinTasks()) {
      catalog_.Put(std::move(t), memory::TaskCatalog::Origin::kBuiltin);
    }
    recognizer_ = *recog::Recognizer::Create({});
    memory_ = std::make_unique<memory::MemoryService>(
        store_.get(), recognizer_.get(), &catalog_, &SystemClock::Get(),
        memory::MemoryConfig{}, nullptr);
    ASSERT_TRUE(memory_->Load().ok());
    server_ = std::make_unique<McpServer>(
        memory_.get(), McpOptions{.server_version = "9.8.7"});
  }
  void TearDown() override {
    server_.reset();
    memory_.reset();
    recognizer_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  McpServer::Reply Post(const std::string& body,
                        Access access = Access::kWrite) {
    McpServer::Post post;
    post.body = body;
    post.content_type = "application/json";
    post.accept = "application/json, text/event-stream";
    post.access = access;
    post.request_id = "req-1";
    return server_->HandlePost(post);
  }
  // A request's JSON-RPC response (HTTP 200).
  json Rpc(const std::string& method, const json& params,
           Access access = Access::kWrite) {
    json request = {{"jsonrpc", "2.0"},
                    {"id", ++next_id_},
                    {"method", method},
                    {"params", params}};
    McpServer::Reply reply = Post(request.dump(), access);
    EXPECT_EQ(reply.status, 200) << reply.body;
    json response = json::parse(reply.body);
    EXPECT_EQ(response["id"], next_id_);
    return response;
  }
  json Call(const std::string& tool, const json& arguments,
            Access access = Access::kWrite) {
    json response =
        Rpc("tools/call", {{"name", tool}, {"arguments", arguments}}, access);
    EXPECT_TRUE(response.contains("result")) << response.dump();
    return response["result"];
  }
  // The error body a failed tool result carries as its text.
  static json ToolError(const json& result) {
    EXPECT_EQ(result.value("isError", false), true) << result.dump();
    EXPECT_FALSE(result.contains("structuredContent"));
    return json::parse(
        result["content"][0]["text"].get<std::string>())["error"];
  }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  memory::TaskCatalog catalog_;
  std::unique_ptr<recog::Recognizer> recognizer_;
  std::unique_ptr<memory::MemoryService> memory_;
  std::unique_ptr<McpServer> server_;
  int next_id_ = 0;
};

TEST_F(McpServerTest, InitializeNegotiatesTheVersion) {
  json r =
      Rpc("initialize", {{"protocolVersion", "2025-06-18"},
                         {"capabilities", json::object()},
                         {"clientInfo", {{"name", "t"}, {"version", "1"}}}});
  EXPECT_EQ(r["result"]["protocolVersion"], "2025-06-18");
  EXPECT_EQ(r["result"]["serverInfo"]["name"], "iomd");
  EXPECT_EQ(r["result"]["serverInfo"]["version"], "9.8.7");
  EXPECT_TRUE(r["result"]["capabilities"].contains("tools"));
  // A version this server does not speak: it answers its newest.
  r = Rpc("initialize", {{"protocolVersion", "2031-01-01"}});
  EXPECT_EQ(r["result"]["protocolVersion"], kProtocolVersions[0]);
  r = Rpc("initialize", json::object());
  EXPECT_EQ(r["error"]["code"], kInvalidParams);
}

TEST_F(McpServerTest, ToolsListHasSchemas) {
  json tools = Rpc("tools/list", json::object())["result"]["tools"];
  std::vector<std::string> names;
  for (const json& t : tools) {
    names.push_back(t["name"]);
    EXPECT_EQ(t["inputSchema"]["type"], "object") << t["name"];
    EXPECT_EQ(t["outputSchema"]["type"], "object") << t["name"];
    EXPECT_FALSE(t["description"].get<std::string>().empty());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"recall", "post_encounter",
                                             "get_instance", "list_instances",
                                             "list_tasks"}));
}

TEST_F(McpServerTest, TryOnceThenOptimalThroughTools) {
  json miss = Call("recall", {{"task", "microwave"}, {"object_key", "mw-1"}});
  ASSERT_FALSE(miss.contains("isError")) << miss.dump();
  EXPECT_EQ(miss["structuredContent"]["hit"], false);
  EXPECT_EQ(miss["structuredContent"]["kind"], "probe");
  // The text block carries the same JSON, for clients before 2025-06-18.
  EXPECT_EQ(json::parse(miss["content"][0]["text"].get<std::string>()),
            miss["structuredContent"]);

  const json encounter = {{"task", "microwave"},
                          {"recall_id", miss["structuredContent"]["recall_id"]},
                          {"object_key", "mw-1"},
                          {"idempotency_key", "ep-1"},
                          {"operations",
                           {{{"op", "open-door"}, {"outcome", "failed"}},
                            {{"op", "release-latch"}, {"outcome", "succeeded"}},
                            {{"op", "open-door"}, {"outcome", "succeeded"}}}},
                          {"success", true}};
  json posted = Call("post_encounter", encounter)["structuredContent"];
  EXPECT_EQ(posted["distillation"], "done");
  EXPECT_EQ(posted["procedure"], json({"release-latch", "open-door"}));
  EXPECT_EQ(posted["replayed"], false);
  json replay = Call("post_encounter", encounter)["structuredContent"];
  EXPECT_EQ(replay["replayed"], true);
  EXPECT_EQ(replay["encounter_id"], posted["encounter_id"]);

  json hit = Call("recall", {{"task", "microwave"},
                             {"object_key", "mw-1"}})["structuredContent"];
  EXPECT_EQ(hit["hit"], true);
  EXPECT_EQ(hit["instance_id"], posted["instance_id"]);
  EXPECT_EQ(hit["procedure"], json({"release-latch", "open-door"}));

  json instance =
      Call("get_instance",
           {{"instance_id", posted["instance_id"]}})["structuredContent"];
  EXPECT_EQ(instance["procedures"]["microwave"]["procedure"],
            json({"release-latch", "open-door"}));
  json page = Call("list_instances",
                   {{"task", "microwave"}, {"limit", 1}})["structuredContent"];
  ASSERT_EQ(page["data"].size(), 1u);
  EXPECT_TRUE(page["next_cursor"].is_null());
  json tasks = Call("list_tasks", json::object())["structuredContent"];
  EXPECT_GE(tasks["data"].size(), 4u);
}

TEST_F(McpServerTest, ToolFailuresAreErrorResults) {
  // The REST parsers' errors, with the same codes and messages.
  json e = ToolError(Call("recall", {{"object_key", "k"}}));
  EXPECT_EQ(e["code"], "invalid_argument");
  EXPECT_EQ(e["request_id"], "req-1");
  e = ToolError(Call("recall", {{"task", "microwave"}, {"imgae", "x"}}));
  EXPECT_EQ(e["code"], "invalid_argument");
  EXPECT_NE(e["message"].get<std::string>().find("imgae"), std::string::npos);
  e = ToolError(Call("recall", {{"task", "microwave"}, {"image", "bm90IGFu"}}));
  EXPECT_EQ(e["code"], "unsupported_media_type");  // base64 of no image
  e = ToolError(Call("recall", {{"task", "no-such"}, {"object_key", "k"}}));
  EXPECT_EQ(e["code"], "unprocessable");
  e = ToolError(Call("get_instance", {{"instance_id", 999}}));
  EXPECT_EQ(e["code"], "not_found");
  e = ToolError(Call("get_instance", {{"instance_id", "1"}}));
  EXPECT_EQ(e["code"], "invalid_argument");
  e = ToolError(Call("list_instances", {{"limit", 0}}));
  EXPECT_EQ(e["code"], "invalid_argument");
  e = ToolError(Call("list_tasks", {{"x", 1}}));
  EXPECT_EQ(e["code"], "invalid_argument");
  e = ToolError(Call("post_encounter", {{"task", "microwave"}}));
  EXPECT_EQ(e["code"], "invalid_argument");
}

TEST_F(McpServerTest, ReadAccessMayNotWrite) {
  json e = ToolError(Call(
      "recall", {{"task", "microwave"}, {"object_key", "k"}}, Access::kRead));
  EXPECT_EQ(e["code"], "permission_denied");
  e = ToolError(Call("post_encounter",
                     {{"task", "microwave"}, {"success", true}},
                     Access::kRead));
  EXPECT_EQ(e["code"], "permission_denied");
  // Nothing was recorded.
  EXPECT_TRUE(Call("list_instances", json::object(),
                   Access::kRead)["structuredContent"]["data"]
                  .empty());
}

TEST_F(McpServerTest, MethodErrors) {
  EXPECT_EQ(Rpc("resources/list", json::object())["error"]["code"],
            kMethodNotFound);
  EXPECT_EQ(Rpc("tools/call", {{"name", "fly"}})["error"]["code"],
            kInvalidParams);
  EXPECT_EQ(Rpc("tools/call", json::object())["error"]["code"], kInvalidParams);
  EXPECT_EQ(Rpc("tools/call",
                {{"name", "list_tasks"}, {"arguments", "x"}})["error"]["code"],
            kInvalidParams);
  EXPECT_EQ(Rpc("ping", json::object())["result"], json::object());
}

TEST_F(McpServerTest, TransportErrorsAre400WithJsonRpcErrors) {
  McpServer::Reply r = Post("{not json");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(json::parse(r.body)["error"]["code"], kParseError);
  EXPECT_TRUE(json::parse(r.body)["id"].is_null());
  r = Post(R"([{"jsonrpc": "2.0", "id": 1, "method": "ping"}])");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(json::parse(r.body)["error"]["code"], kInvalidRequest);
  r = Post(
      R"({"jsonrpc": "2.0", "id": 4, "method": "tools/list", "params": 1})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(json::parse(r.body)["error"]["code"], kInvalidParams);
  EXPECT_EQ(json::parse(r.body)["id"], 4);
}

TEST_F(McpServerTest, NotificationsAndResponsesAre202WithoutBody) {
  McpServer::Reply r =
      Post(R"({"jsonrpc": "2.0", "method": "notifications/initialized"})");
  EXPECT_EQ(r.status, 202);
  EXPECT_TRUE(r.body.empty());
  r = Post(R"({"jsonrpc": "2.0", "method": "tools/call",
               "params": {"name": "recall", "arguments": {"task": "microwave",
                          "object_key": "k"}}})");
  EXPECT_EQ(r.status, 202);  // a notification is never answered, nor run
  EXPECT_TRUE(
      Call("list_instances", json::object())["structuredContent"]["data"]
          .empty());
  r = Post(R"({"jsonrpc": "2.0", "id": 5, "result": {}})");
  EXPECT_EQ(r.status, 202);
}

TEST_F(McpServerTest, HeadersAreChecked) {
  const std::string ping = R"({"jsonrpc": "2.0", "id": 1, "method": "ping"})";
  McpServer::Post post;
  post.body = ping;
  EXPECT_EQ(server_->HandlePost(post).status, 200);  // curl without headers
  post.protocol_version = "2025-06-18";
  EXPECT_EQ(server_->HandlePost(post).status, 200);
  post.protocol_version = "1999-01-01";
  McpServer::Reply r = server_->HandlePost(post);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(json::parse(r.body)["error"]["code"], kInvalidRequest);
  post.protocol_version.reset();
  post.accept = "text/event-stream";
  EXPECT_EQ(server_->HandlePost(post).status, 400);
  post.accept = "*/*";
  EXPECT_EQ(server_->HandlePost(post).status, 200);
  post.content_type = "text/plain";
  EXPECT_EQ(server_->HandlePost(post).status, 400);
  post.content_type = "application/json; charset=utf-8";
  EXPECT_EQ(server_->HandlePost(post).status, 200);
}

TEST_F(McpServerTest, CrossSiteOriginIsRefused) {
  const std::string ping = R"({"jsonrpc": "2.0", "id": 1, "method": "ping"})";
  McpServer::Post post;
  post.body = ping;
  post.host = "127.0.0.1:8080";
  post.origin = "http://127.0.0.1:8080";
  EXPECT_EQ(server_->HandlePost(post).status, 200);
  post.origin = "https://127.0.0.1:8080";
  EXPECT_EQ(server_->HandlePost(post).status, 200);
  post.origin = "http://evil.example";
  EXPECT_EQ(server_->HandlePost(post).status, 403);
  post.origin = "null";
  EXPECT_EQ(server_->HandlePost(post).status, 403);
}

}  // namespace
}  // namespace iom::mcp
