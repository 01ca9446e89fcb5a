#include "policy/labeller.h"

#include <gtest/gtest.h>

#include <sstream>

#include "proto/catalog.h"

namespace iom::policy {
namespace {

std::map<std::string, Task> Catalog() {
  std::map<std::string, Task> out;
  for (Task& t : *BuiltinTasks()) out.emplace(t.name(), std::move(t));
  return out;
}

TEST(LabellerTest, LabelsThePaperExamplesAndSkipsBadLines) {
  std::istringstream in(
      R"({"id": 1, "task": "door", "operations": [{"op": "turn-clockwise", "outcome": "failed"}, {"op": "turn-counterclockwise", "outcome": "succeeded"}, {"op": "open-door", "outcome": "succeeded"}]})"
      "\n"
      "not json\n"
      R"({"task": "door", "operations": [{"op": "kick", "outcome": "failed"}]})"
      "\n\n"
      R"({"id": "b", "task": "bottle", "operations": [{"op": "lift-cap", "outcome": "failed"}, {"op": "unscrew-cap", "outcome": "succeeded"}, {"op": "lift-cap", "outcome": "succeeded"}]})"
      "\n");
  std::ostringstream out, errors;
  const LabelStats stats = LabelStream(Catalog(), in, out, errors);
  EXPECT_EQ(stats.labelled, 2u);
  EXPECT_EQ(stats.rejected, 2u);
  EXPECT_NE(errors.str().find("line 2"), std::string::npos);
  EXPECT_NE(errors.str().find("line 3"), std::string::npos);
  std::istringstream lines(out.str());
  std::string line;
  std::getline(lines, line);
  const auto door = nlohmann::json::parse(line);
  EXPECT_EQ(door["id"], 1);
  EXPECT_EQ(door["training_conditions"],
            nlohmann::json::parse(R"([["turn-clockwise", "open-door"]])"));
  EXPECT_EQ(door["encodings"][0]["text"], "[turn-clockwise, open-door]");
  std::getline(lines, line);
  EXPECT_EQ(nlohmann::json::parse(line)["training_conditions"],
            nlohmann::json::parse(R"([["lift-cap"]])"));
}

}  // namespace
}  // namespace iom::policy
