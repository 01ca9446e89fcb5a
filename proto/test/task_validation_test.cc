// Malformed or inconsistent task files are rejected with a message that
// names the field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "proto/task.h"

namespace iom {
namespace {

using json = nlohmann::ordered_json;

json Microwave() {
  return json::parse(R"({
    "name": "microwave", "instruction": "open the microwave",
    "variables": {"latched": {"values": [false, true], "hidden": true},
                  "open": {"values": [false, true], "initial": false}},
    "operations": {
      "open-door": {"requires": {"latched": false}, "effects": {"open": true}},
      "release-latch": {"effects": {"latched": false}}},
    "goal": {"open": true},
    "procedures": [["open-door"], ["release-latch", "open-door"]],
    "probes": [["open-door"]]
  })");
}

struct Case {
  std::string what;
  std::function<void(json&)> mutate;
  StatusCode code;
  std::string message_part;
};

TEST(TaskValidationTest, TheBaseTaskIsValid) {
  StatusOr<Task> task = Task::FromJson(Microwave());
  ASSERT_TRUE(task.ok()) << task.status().ToString();
}

TEST(TaskValidationTest, ErrorsNameTheField) {
  const StatusCode kBad = StatusCode::kInvalidArgument;
  const StatusCode kWrong = StatusCode::kUnprocessable;
  const std::vector<Case> cases = {
      {"unknown variable in requires",
       [](json& j) {
         j["operations"]["open-door"]["requires"] = {{"latchd", false}};
       },
       kWrong, "operations.open-door.requires.latchd: unknown variable"},
      {"unknown variable in effects",
       [](json& j) {
         j["operations"]["release-latch"]["effects"] = {{"x", 1}};
       },
       kWrong, "operations.release-latch.effects.x: unknown variable"},
      {"op without effect",
       [](json& j) { j["operations"]["release-latch"].erase("effects"); },
       kWrong,
       "operations.release-latch.effects: the operation changes nothing"},
      {"goal unreachable from a hidden state",
       [](json& j) {
         j["operations"].erase("release-latch");
         j.erase("procedures");
         j.erase("probes");
       },
       kWrong, "goal: unreachable from hidden state {\"latched\":true}"},
      {"procedure fails from every state",
       [](json& j) { j["procedures"].push_back({"release-latch"}); }, kWrong,
       "procedures[2]: fails from every hidden state"},
      {"procedure names an unknown op",
       [](json& j) { j["procedures"][1][0] = "release"; }, kWrong,
       "procedures[1][0]: task 'microwave' has no operation 'release'"},
      {"probe that uncovers nothing",
       [](json& j) {
         j["probes"] =
             json::array({json::array({"release-latch", "open-door"})});
       },
       kWrong, "probes[0]: does not uncover the hidden state"},
      {"value of the wrong type",
       [](json& j) {
         j["goal"] = {{"open", 1}};
       },
       kBad, "goal.open: expected a boolean"},
      {"value outside the domain",
       [](json& j) { j["variables"]["open"]["initial"] = 3; }, kBad,
       "variables.open.initial: expected a boolean"},
      {"missing instruction", [](json& j) { j.erase("instruction"); }, kBad,
       "instruction: required"},
      {"unknown top-level field",
       [](json& j) { j["procedure"] = json::array(); }, kBad,
       "procedure: unknown field"},
      {"bad persistence", [](json& j) { j["between_encounters"] = "forever"; },
       kBad, "between_encounters: expected \"reset\" or \"persist\""},
      {"empty variables", [](json& j) { j["variables"] = json::object(); },
       kBad, "variables: required"},
      {"duplicate values",
       [](json& j) {
         j["variables"]["open"]["values"] = {false, false};
       },
       kBad, "variables.open.values[1]: duplicate value"},
      {"at_least on a boolean",
       [](json& j) {
         j["operations"]["open-door"]["requires"] = {
             {"latched", {{"at_least", true}}}};
       },
       kWrong, "at_least needs an integer variable"},
      {"no procedure optimal for a state",
       [](json& j) {
         j["procedures"] = json::array({json::array({"open-door"})});
         j.erase("probes");
       },
       kWrong, "procedures: no listed procedure is optimal for"},
  };
  for (const Case& c : cases) {
    json j = Microwave();
    c.mutate(j);
    StatusOr<Task> task = Task::FromJson(j);
    ASSERT_FALSE(task.ok()) << c.what;
    EXPECT_EQ(task.status().code(), c.code)
        << c.what << ": " << task.status().ToString();
    EXPECT_NE(task.status().message().find(c.message_part), std::string::npos)
        << c.what << ": got '" << task.status().message() << "'";
  }
}

TEST(TaskValidationTest, NotJsonIsInvalidArgument) {
  EXPECT_EQ(Task::FromJsonText("{\"name\":").status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(Task::FromJsonText("[]").status().code(),
            StatusCode::kInvalidArgument);
}

TEST(TaskValidationTest, OmittedSetsAreDerived) {
  json j = Microwave();
  j.erase("procedures");
  j.erase("probes");
  StatusOr<Task> task = Task::FromJson(j);
  ASSERT_TRUE(task.ok()) << task.status().ToString();
  EXPECT_EQ(
      task->procedures(),
      (std::vector<Procedure>{{"open-door"}, {"release-latch", "open-door"}}));
  EXPECT_EQ(task->probes(), std::vector<Procedure>{{"open-door"}});
}

}  // namespace
}  // namespace iom
