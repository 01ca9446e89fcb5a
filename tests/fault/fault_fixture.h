// Shared pieces of the fault tests: the daemon fixture of the integration
// tests, plus an independent check of the database file (libsqlite3
// directly, read-only, not through the store under test) and the robot
// requests the tests stream.
#ifndef IOM_TESTS_FAULT_FAULT_FIXTURE_H_
#define IOM_TESTS_FAULT_FAULT_FIXTURE_H_

#include <string>
#include <vector>

#include "tests/integration/daemon_fixture.h"

namespace iom::testing {

// Runs PRAGMA integrity_check and foreign_key_check on `db_path` and the
// invariants no committed state may break (an encounter has exactly its
// frames, a pending encounter has a live job, a distilled one a procedure
// with its history row, an instance has its encounter). Returns one line
// per problem; empty means sound. Opens the file read-only, so it works
// while iomd runs (WAL) and after a crash (the WAL is read, not changed).
std::vector<std::string> CheckDatabase(const std::string& db_path);

// Runs one SQL query returning a single integer (e.g. a count).
int64_t QueryInt(const std::string& db_path, const std::string& sql);

// Whether the environment asks for the long runs (IOM_FAULT_LONG=1).
bool LongMode();

// A robot's encounter: microwave, ops with outcomes (rule-distilled at
// once) or without (a VLM job), `frames` small camera frames.
nlohmann::json LabelledEncounter(const std::string& key, int frames,
                                 bool latched, int seed);
nlohmann::json UnlabelledEncounter(const std::string& key, int frames,
                                   int seed);
// The procedure the rule distiller (or the mock VLM) must store for them.
nlohmann::json ExpectedProcedure(bool latched);

class FaultTest : public DaemonTest {
 protected:
  std::string DbPath() const { return (dir_ / "data" / "iom.db").string(); }
  std::string ControlPath() const { return (dir_ / "fault.control").string(); }
  // iomd with the fault shim preloaded on its data dir.
  void StartDaemonWithShim(std::vector<std::string> args = {},
                           std::map<std::string, std::string> env = {});
  // Turns the shim on with `spec` (see fault_shim.cc) or off.
  void SetFault(const std::string& spec);
  void ClearFault();
  // Calls failed by the shim while it was last switched on.
  int64_t InjectedFaults() const;
  // A fresh client for the current daemon port.
  std::unique_ptr<httplib::Client> NewClient(int read_timeout_s = 30) const;
};

}  // namespace iom::testing

#endif  // IOM_TESTS_FAULT_FAULT_FIXTURE_H_
