// The store backends the shared suite runs on, and the fixture its tests
// derive from.
//
// The backend-agnostic store tests (store_test, store_log_test,
// recall_log_test, change_seq_test, concurrency_test) are TEST_P over
// AllBackends(): each backend must pass every one of them, so the
// guarantees of store.h and txn.h hold whatever --database-url picks.
// SQLite-only behaviour (files, WAL, locking, crash recovery, migrations)
// is tested in sqlite_test, migration_test and crash_test.
//
// Adding a backend: one entry in AllBackends() (backends.cc).
//
// Thread-safety: AllBackends() is safe from any thread; a BackendHarness
// belongs to one test.
#ifndef IOM_SERVER_STORE_TEST_BACKENDS_H_
#define IOM_SERVER_STORE_TEST_BACKENDS_H_

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/store.h"

namespace iom::store::testing {

struct HarnessOptions {
  const Clock* clock = &SystemClock::Get();
  // Connections for reads (the pool size); 0: the backend's default.
  int read_connections = 0;
};

// One fresh, empty database for one test, and whatever it lives in (a
// temporary directory, a database in a cluster), removed by the destructor.
// Destroy every Store opened from it first.
class BackendHarness {
 public:
  virtual ~BackendHarness() = default;
  // Opens the harness's database: empty the first time, and what earlier
  // stores left in it when opened again (a daemon restart).
  virtual StatusOr<std::unique_ptr<Store>> Open(
      const HarnessOptions& options) = 0;
};

struct Backend {
  std::string name;  // a test-name suffix: letters and digits only
  std::function<std::unique_ptr<BackendHarness>()> make_harness;
};

// Every backend the suite runs on.
const std::vector<Backend>& AllBackends();

// For INSTANTIATE_TEST_SUITE_P's name generator and gtest's printing.
std::string BackendName(const ::testing::TestParamInfo<Backend>& info);
inline void PrintTo(const Backend& backend, std::ostream* os) {
  *os << backend.name;
}

// The fixture of the shared suite: store_ is a fresh store of the backend
// under test, on clock_.
class BackendTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override;
  // Closes store_ and opens the same database again.
  Status Reopen();

  FakeClock clock_;
  HarnessOptions options_{.clock = &clock_};
  std::unique_ptr<BackendHarness> harness_;
  std::unique_ptr<Store> store_;  // declared last: closed first
};

}  // namespace iom::store::testing

// In each test file of the suite, after its TEST_Ps.
#define IOM_INSTANTIATE_FOR_ALL_BACKENDS(fixture)                \
  INSTANTIATE_TEST_SUITE_P(                                      \
      Backends, fixture,                                         \
      ::testing::ValuesIn(::iom::store::testing::AllBackends()), \
      ::iom::store::testing::BackendName)

#endif  // IOM_SERVER_STORE_TEST_BACKENDS_H_
