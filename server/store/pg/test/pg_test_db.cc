#include "server/store/pg/test/pg_test_db.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <utility>

#include "server/store/pg/conn.h"

namespace iom::store::pg::testing {
namespace {

std::atomic<int> counter{0};

StatusOr<std::unique_ptr<Conn>> Admin(const std::string& url) {
  return Conn::Open({.url = url, .statement_timeout_ms = 30000});
}

}  // namespace

StatusOr<std::string> ClusterUrl() {
  const char* file = std::getenv("IOM_TEST_PG_URL_FILE");
  if (file == nullptr || *file == '\0') {
    return FailedPrecondition(
        "IOM_TEST_PG_URL_FILE is not set: run the test through ctest, whose "
        "fixture iom_pg_cluster starts the PostgreSQL cluster");
  }
  std::ifstream in(file);
  std::string url;
  if (!in || !std::getline(in, url) || url.empty()) {
    return FailedPrecondition(std::string("no cluster URL in ") + file +
                              ": the fixture pg_cluster_start failed");
  }
  return url;
}

std::string UrlForDatabase(const std::string& url, const std::string& dbname) {
  // pg_cluster.sh writes postgresql://iom@/postgres?host=...
  const size_t query = url.find('?');
  const size_t slash = url.rfind('/', query);
  return url.substr(0, slash + 1) + dbname +
         (query == std::string::npos ? "" : url.substr(query));
}

TestDatabase::TestDatabase(std::string admin_url, std::string name)
    : admin_url_(std::move(admin_url)),
      name_(std::move(name)),
      url_(UrlForDatabase(admin_url_, name_)) {}

TestDatabase::TestDatabase(TestDatabase&& other) noexcept
    : admin_url_(std::move(other.admin_url_)),
      name_(std::exchange(other.name_, "")),
      url_(std::move(other.url_)) {}

StatusOr<TestDatabase> TestDatabase::Create() {
  IOM_ASSIGN_OR_RETURN(std::string admin_url, ClusterUrl());
  IOM_ASSIGN_OR_RETURN(std::unique_ptr<Conn> admin, Admin(admin_url));
  std::string name = "iomtest_" + std::to_string(::getpid()) + "_" +
                     std::to_string(counter.fetch_add(1));
  // template0 with FILE_COPY: the cluster runs with fsync off, so copying
  // the few files of an empty template is the fastest way to a fresh one.
  IOM_RETURN_IF_ERROR(admin->Run(
      "CREATE DATABASE " + name + " TEMPLATE template0 STRATEGY FILE_COPY",
      "create test database"));
  return TestDatabase(std::move(admin_url), std::move(name));
}

TestDatabase::~TestDatabase() {
  if (name_.empty()) return;
  StatusOr<std::unique_ptr<Conn>> admin = Admin(admin_url_);
  if (admin.ok()) {
    (void)(*admin)->Run("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)",
                        "drop test database");
  }
}

}  // namespace iom::store::pg::testing
