// Helpers shared by the store tests: Status assertions and a temporary
// directory that is removed with its contents.
#ifndef IOM_SERVER_STORE_TEST_TEST_UTIL_H_
#define IOM_SERVER_STORE_TEST_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <string>

#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/store.h"

#define IOM_TEST_CONCAT_INNER_(a, b) a##b
#define IOM_TEST_CONCAT_(a, b) IOM_TEST_CONCAT_INNER_(a, b)

#define EXPECT_OK(expr)                            \
  do {                                             \
    const ::iom::Status iom_s_ = (expr);           \
    EXPECT_TRUE(iom_s_.ok()) << iom_s_.ToString(); \
  } while (0)
#define ASSERT_OK(expr)                            \
  do {                                             \
    const ::iom::Status iom_s_ = (expr);           \
    ASSERT_TRUE(iom_s_.ok()) << iom_s_.ToString(); \
  } while (0)
#define ASSERT_OK_AND_ASSIGN(lhs, expr) \
  ASSERT_OK_AND_ASSIGN_IMPL_(IOM_TEST_CONCAT_(iom_sor_, __LINE__), lhs, expr)
#define ASSERT_OK_AND_ASSIGN_IMPL_(tmp, lhs, expr)  \
  auto tmp = (expr);                                \
  ASSERT_TRUE(tmp.ok()) << tmp.status().ToString(); \
  lhs = std::move(tmp).value()

// ASSERT_* for callbacks that return Status (Store::Read/Write bodies).
#define TXN_ASSERT(cond)                                       \
  do {                                                         \
    if (!(cond)) {                                             \
      ADD_FAILURE() << "failed: " #cond;                       \
      return ::iom::Internal("test assertion failed: " #cond); \
    }                                                          \
  } while (0)

namespace iom::store::testing {

// A fresh directory under $TMPDIR (or /tmp), deleted by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// An encounter for `task` with the given idempotency key (none if empty).
EncounterRecord MakeEncounter(const std::string& task,
                              const std::string& idempotency_key = "");

}  // namespace iom::store::testing

#endif  // IOM_SERVER_STORE_TEST_TEST_UTIL_H_
