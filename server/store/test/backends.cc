#include "server/store/test/backends.h"

#include <optional>
#include <utility>

#include "server/store/pg/store.h"
#include "server/store/pg/test/pg_test_db.h"
#include "server/store/sqlite_store.h"
#include "server/store/test/test_util.h"

namespace iom::store::testing {
namespace {

// A SQLite file in a temporary directory.
class SqliteHarness : public BackendHarness {
 public:
  StatusOr<std::unique_ptr<Store>> Open(
      const HarnessOptions& options) override {
    SqliteStoreOptions sqlite{
        .path = dir_.File("iom.db"),
        // NORMAL keeps the suite about behaviour, not fsync speed;
        // durability across crashes is crash_test's.
        .synchronous_full = false,
        .clock = options.clock,
    };
    if (options.read_connections > 0) {
      sqlite.reader_connections = options.read_connections;
    }
    IOM_ASSIGN_OR_RETURN(std::unique_ptr<SqliteStore> store,
                         SqliteStore::Open(sqlite));
    return std::unique_ptr<Store>(std::move(store));
  }

 private:
  TempDir dir_;
};

// A fresh database on the throwaway PostgreSQL cluster (the ctest fixture
// iom_pg_cluster), dropped with the harness; reopening it is a restart.
class PostgresqlHarness : public BackendHarness {
 public:
  StatusOr<std::unique_ptr<Store>> Open(
      const HarnessOptions& options) override {
    if (!db_) {
      IOM_ASSIGN_OR_RETURN(pg::testing::TestDatabase db,
                           pg::testing::TestDatabase::Create());
      db_.emplace(std::move(db));
    }
    pg::PgStoreOptions pg{.conn = {.url = db_->url()},
                          .lease = {.replica_id = "suite"},
                          .clock = options.clock};
    if (options.read_connections > 0) {
      pg.pool_size = options.read_connections + 1;  // and one writer
    }
    IOM_ASSIGN_OR_RETURN(std::unique_ptr<pg::PgStore> store,
                         pg::PgStore::Open(std::move(pg)));
    return std::unique_ptr<Store>(std::move(store));
  }

 private:
  std::optional<pg::testing::TestDatabase> db_;
};

}  // namespace

const std::vector<Backend>& AllBackends() {
  static const std::vector<Backend> backends = {
      {"Sqlite", [] { return std::make_unique<SqliteHarness>(); }},
      {"Postgresql", [] { return std::make_unique<PostgresqlHarness>(); }},
  };
  return backends;
}

std::string BackendName(const ::testing::TestParamInfo<Backend>& info) {
  return info.param.name;
}

void BackendTest::SetUp() {
  harness_ = GetParam().make_harness();
  ASSERT_OK_AND_ASSIGN(store_, harness_->Open(options_));
}

Status BackendTest::Reopen() {
  store_.reset();
  IOM_ASSIGN_OR_RETURN(store_, harness_->Open(options_));
  return Status::Ok();
}

}  // namespace iom::store::testing
