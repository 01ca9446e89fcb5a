#include "server/store/test/test_util.h"

#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace iom::store::testing {

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern =
      std::string(base != nullptr && *base != '\0' ? base : "/tmp") +
      "/iom_store_test_XXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (::mkdtemp(buffer.data()) == nullptr) {
    ADD_FAILURE() << "mkdtemp failed for " << pattern;
  }
  path_ = buffer.data();
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

EncounterRecord MakeEncounter(const std::string& task,
                              const std::string& idempotency_key) {
  EncounterRecord e;
  e.task = task;
  e.robot_id = "robot-1";
  if (!idempotency_key.empty()) e.idempotency_key = idempotency_key;
  e.body = R"({"success":true,"operations":[{"op":"open-door",)"
           R"("outcome":"succeeded"}]})";
  e.distillation = DistillationState::kPending;
  return e;
}

}  // namespace iom::store::testing
