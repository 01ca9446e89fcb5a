#include "tests/fault/fault_fixture.h"

#include <sqlite3.h>

#include <cstdlib>
#include <fstream>
#include <thread>

namespace iom::testing {
namespace {

using json = nlohmann::json;

class ReadOnlyDb {
 public:
  explicit ReadOnlyDb(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) !=
        SQLITE_OK) {
      error_ = db_ ? sqlite3_errmsg(db_) : "cannot open";
    }
    if (db_) sqlite3_busy_timeout(db_, 5000);
  }
  ~ReadOnlyDb() { sqlite3_close(db_); }
  const std::string& error() const { return error_; }

  // Every row's first column as text; an error is returned as one row.
  std::vector<std::string> Column(const std::string& sql) {
    std::vector<std::string> out;
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      return {"sql error: " + std::string(sqlite3_errmsg(db_)) + " in " + sql};
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(st, 0);
      out.emplace_back(text ? reinterpret_cast<const char*>(text) : "NULL");
    }
    if (rc != SQLITE_DONE) {
      out.push_back("sql error: " + std::string(sqlite3_errmsg(db_)));
    }
    sqlite3_finalize(st);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
  std::string error_;
};

std::string Jpeg(int seed, int view) { return SceneJpeg(seed, view, 160, 120); }

json ImageJson(const std::string& bytes) {
  return {{"data", Base64Encode(bytes)}};
}

json Op(const char* op, const char* outcome) {
  return {{"op", op}, {"outcome", outcome}};
}

}  // namespace

std::vector<std::string> CheckDatabase(const std::string& db_path) {
  ReadOnlyDb db(db_path);
  if (!db.error().empty()) return {"open: " + db.error()};
  std::vector<std::string> problems;
  const std::vector<std::string> integrity =
      db.Column("PRAGMA integrity_check");
  if (integrity != std::vector<std::string>{"ok"}) {
    for (const std::string& line : integrity) {
      problems.push_back("integrity_check: " + line);
    }
  }
  struct Invariant {
    const char* what;
    const char* sql;  // returns the offending ids
  };
  static const Invariant kInvariants[] = {
      {"foreign key violation in", "PRAGMA foreign_key_check"},
      {"encounter whose frame_count differs from its frames",
       "SELECT e.id FROM encounters e WHERE e.frame_count != "
       "(SELECT count(*) FROM encounter_frames f WHERE f.encounter_id = e.id)"},
      {"encounter with a gap in its frame indices",
       "SELECT encounter_id FROM encounter_frames GROUP BY encounter_id "
       "HAVING min(idx) != 0 OR max(idx) != count(*) - 1"},
      {"pending encounter without a queued or running job",
       "SELECT e.id FROM encounters e WHERE e.distillation = 'pending' AND "
       "NOT EXISTS (SELECT 1 FROM jobs j WHERE j.encounter_id = e.id AND "
       "j.state IN ('queued', 'running'))"},
      {"distilled encounter whose instance has no procedure for the task",
       "SELECT e.id FROM encounters e WHERE e.distillation = 'done' AND "
       "e.instance_id IS NOT NULL AND NOT EXISTS (SELECT 1 FROM procedures p "
       "WHERE p.instance_id = e.instance_id AND p.task = e.task)"},
      {"procedure without the history row of its version",
       "SELECT p.instance_id FROM procedures p WHERE NOT EXISTS (SELECT 1 "
       "FROM procedure_history h WHERE h.instance_id = p.instance_id AND "
       "h.task = p.task AND h.version = p.version)"},
      {"instance without an encounter",
       "SELECT i.id FROM instances i WHERE NOT EXISTS (SELECT 1 FROM "
       "encounters e WHERE e.instance_id = i.id)"},
      {"key view of an instance without an encounter",
       "SELECT k.id FROM instance_keys k WHERE k.encounter_id IS NOT NULL AND "
       "NOT EXISTS (SELECT 1 FROM encounters e WHERE e.id = k.encounter_id)"},
  };
  for (const Invariant& inv : kInvariants) {
    for (const std::string& id : db.Column(inv.sql)) {
      problems.push_back(std::string(inv.what) + ": " + id);
    }
  }
  return problems;
}

int64_t QueryInt(const std::string& db_path, const std::string& sql) {
  ReadOnlyDb db(db_path);
  const std::vector<std::string> rows = db.Column(sql);
  if (rows.size() != 1) return -1;
  return std::atoll(rows[0].c_str());
}

bool LongMode() {
  const char* v = std::getenv("IOM_FAULT_LONG");
  return v != nullptr && std::string(v) == "1";
}

json LabelledEncounter(const std::string& key, int frames, bool latched,
                       int seed) {
  json images = json::array();
  for (int i = 0; i < frames; ++i) {
    images.push_back(ImageJson(Jpeg(seed, i)));
  }
  const json ops = latched ? json::array({Op("open-door", "failed"),
                                          Op("release-latch", "succeeded"),
                                          Op("open-door", "succeeded")})
                           : json::array({Op("open-door", "succeeded")});
  return {{"task", "microwave"},    {"object_key", key},
          {"idempotency_key", key}, {"robot_id", "fault-robot"},
          {"frames", images},       {"operations", ops},
          {"success", true}};
}

json UnlabelledEncounter(const std::string& key, int frames, int seed) {
  json images = json::array();
  for (int i = 0; i < frames; ++i) {
    images.push_back(ImageJson(Jpeg(seed, i)));
  }
  return {{"task", "microwave"},
          {"object_key", key},
          {"idempotency_key", key},
          {"frames", images},
          {"operations",
           {{{"op", "open-door"}},
            {{"op", "release-latch"}},
            {{"op", "open-door"}}}},
          {"actions", {{0.0, 0.1}, {0.2, 0.3}, {0.4, 0.5}}},
          {"success", true}};
}

json ExpectedProcedure(bool latched) {
  return latched ? json({"release-latch", "open-door"}) : json({"open-door"});
}

void FaultTest::StartDaemonWithShim(std::vector<std::string> args,
                                    std::map<std::string, std::string> env) {
  env["LD_PRELOAD"] = IOM_FAULT_SHIM;
  env["IOM_FAULT_PATH"] = (dir_ / "data").string();
  env["IOM_FAULT_CONTROL"] = ControlPath();
  // A sanitizer build's runtime insists on coming first in the library
  // list; the shim only wraps libc calls, so the order does not matter.
  env["ASAN_OPTIONS"] = "verify_asan_link_order=0:detect_leaks=0";
  StartDaemon(std::move(args), std::move(env));
}

void FaultTest::SetFault(const std::string& spec) {
  // Written to a temporary name and renamed, so the shim never reads a
  // half-written control file.
  const std::string tmp = ControlPath() + ".tmp";
  std::ofstream(tmp) << spec << "\n";
  std::filesystem::rename(tmp, ControlPath());
}

void FaultTest::ClearFault() { std::filesystem::remove(ControlPath()); }

int64_t FaultTest::InjectedFaults() const {
  std::ifstream in(ControlPath() + ".count");
  int64_t n = -1;
  in >> n;
  return n;
}

std::unique_ptr<httplib::Client> FaultTest::NewClient(
    int read_timeout_s) const {
  auto c = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
  c->set_tcp_nodelay(true);
  c->set_read_timeout(read_timeout_s, 0);
  c->set_connection_timeout(5, 0);
  return c;
}

}  // namespace iom::testing
