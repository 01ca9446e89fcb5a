// Test support: a fresh, empty database on the throwaway cluster that the
// ctest fixture iom_pg_cluster started (pg_cluster.sh), per test.
//
// The cluster's admin URL is read from the file named by
// IOM_TEST_PG_URL_FILE. When the variable or the file is missing (the
// fixture did not run or failed) the test FAILS: PostgreSQL tests are never
// skipped.
//
// Thread-safety: not thread-safe; one per test.
#ifndef IOM_SERVER_STORE_PG_TEST_PG_TEST_DB_H_
#define IOM_SERVER_STORE_PG_TEST_PG_TEST_DB_H_

#include <string>

#include "proto/status.h"

namespace iom::store::pg::testing {

// The admin URL of the cluster (role iom, database postgres).
StatusOr<std::string> ClusterUrl();

// `url` with its database name replaced by `dbname`.
std::string UrlForDatabase(const std::string& url, const std::string& dbname);

// CREATE DATABASE on construction, DROP DATABASE ... WITH (FORCE) on
// destruction.
class TestDatabase {
 public:
  // A fresh database named after the process and a counter.
  static StatusOr<TestDatabase> Create();
  TestDatabase(TestDatabase&& other) noexcept;
  TestDatabase& operator=(TestDatabase&&) = delete;
  ~TestDatabase();

  const std::string& url() const { return url_; }
  const std::string& admin_url() const { return admin_url_; }
  const std::string& name() const { return name_; }

 private:
  TestDatabase(std::string admin_url, std::string name);
  std::string admin_url_;
  std::string name_;
  std::string url_;
};

}  // namespace iom::store::pg::testing

#endif  // IOM_SERVER_STORE_PG_TEST_PG_TEST_DB_H_
