#include "robot/spool.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <random>

#include "robot/durable_file.h"

namespace iom::robot {
namespace {

namespace fs = std::filesystem;

constexpr char kSuffix[] = ".encounter.json";
constexpr size_t kMaxFileStem = 200;

bool Plain(char c, bool first) {
  const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                     (c >= '0' && c <= '9');
  return alnum || (!first && (c == '_' || c == '-' || c == '.'));
}

// Reversible: plain characters stay, the rest become %XX.
std::string EscapeKey(const std::string& key) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (size_t i = 0; i < key.size(); ++i) {
    const auto c = static_cast<unsigned char>(key[i]);
    if (Plain(key[i], i == 0)) {
      out += key[i];
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::optional<std::string> UnescapeKey(const std::string& stem) {
  std::string out;
  for (size_t i = 0; i < stem.size(); ++i) {
    if (stem[i] != '%') {
      out += stem[i];
      continue;
    }
    if (i + 2 >= stem.size()) return std::nullopt;
    const std::string hex = stem.substr(i + 1, 2);
    if (!std::isxdigit(static_cast<unsigned char>(hex[0])) ||
        !std::isxdigit(static_cast<unsigned char>(hex[1]))) {
      return std::nullopt;
    }
    out += static_cast<char>(std::stoi(hex, nullptr, 16));
    i += 2;
  }
  return out;
}

std::string Describe(const client::Error& e) { return e.ToString(); }

}  // namespace

PostFate ClassifyPost(const client::Result<client::EncounterResult>& result) {
  if (result.ok()) return PostFate::kDelivered;
  switch (result.error().http_status) {
    case 400:
    case 409:
    case 413:
    case 415:
    case 422:
      return PostFate::kReject;
    default:
      return PostFate::kKeep;
  }
}

StatusOr<std::unique_ptr<Spool>> Spool::Open(const std::string& dir) {
  if (dir.empty()) return InvalidArgument("spool: empty directory");
  IOM_RETURN_IF_ERROR(EnsureDirectory(dir + "/rejected"));
  return std::unique_ptr<Spool>(new Spool(dir));
}

std::string Spool::PathOf(const std::string& key) const {
  return dir_ + "/" + EscapeKey(key) + kSuffix;
}

Status Spool::Put(const client::EncounterRequest& request) {
  if (!request.idempotency_key || request.idempotency_key->empty() ||
      request.idempotency_key->size() > 256 ||
      EscapeKey(*request.idempotency_key).size() > kMaxFileStem) {
    return InvalidArgument(
        "spool: the encounter needs an idempotency key of "
        "at most 256 (plain) characters");
  }
  return WriteFileDurably(PathOf(*request.idempotency_key), Encode(request));
}

StatusOr<std::vector<std::string>> Spool::Pending() const {
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, std::string>> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t suffix = sizeof(kSuffix) - 1;
    if (!entry.is_regular_file() || name.size() <= suffix || name[0] == '.' ||
        name.compare(name.size() - suffix, suffix, kSuffix) != 0) {
      continue;
    }
    std::optional<std::string> key =
        UnescapeKey(name.substr(0, name.size() - suffix));
    if (!key) continue;  // not a file of ours
    std::error_code time_ec;
    found.emplace_back(entry.last_write_time(time_ec), *key);
  }
  if (ec) {
    return Unavailable("spool: cannot list " + dir_ + ": " + ec.message());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> keys;
  for (auto& [time, key] : found) keys.push_back(std::move(key));
  return keys;
}

StatusOr<client::EncounterRequest> Spool::Get(const std::string& key) const {
  IOM_ASSIGN_OR_RETURN(std::string text, ReadWholeFile(PathOf(key)));
  return Decode(text);
}

Status Spool::Remove(const std::string& key) {
  return RemoveFileDurably(PathOf(key));
}

Status Spool::Reject(const std::string& key, const std::string& reason) {
  const std::string stem = EscapeKey(key);
  IOM_RETURN_IF_ERROR(WriteFileDurably(
      dir_ + "/rejected/" + stem + ".reason.txt", reason + "\n"));
  return RenameDurably(PathOf(key), dir_ + "/rejected/" + stem + kSuffix);
}

bool Spool::Claim(const std::string& key) {
  std::lock_guard<std::mutex> lock(mu_);
  return claimed_.insert(key).second;
}

void Spool::Release(const std::string& key) {
  std::lock_guard<std::mutex> lock(mu_);
  claimed_.erase(key);
}

PostFate Spool::FlushOne(client::Client& client, const std::string& key,
                         FlushStats& stats) {
  StatusOr<client::EncounterRequest> request = Get(key);
  if (!request.ok()) {
    if (request.status().code() == StatusCode::kNotFound) {
      return PostFate::kDelivered;  // gone meanwhile: sent by another flush
    }
    spdlog::error("robot: spool: unreadable {}: {}", key,
                  request.status().message());
    if (Reject(key, "unreadable: " + request.status().message()).ok()) {
      ++stats.rejected;
    }
    return PostFate::kReject;
  }
  client::Result<client::EncounterResult> posted =
      client.PostEncounter(*request);
  const PostFate fate = ClassifyPost(posted);
  Status done = Status::Ok();
  if (fate == PostFate::kDelivered) {
    done = Remove(key);
    ++stats.delivered;
    spdlog::info("robot: spool: delivered {} as encounter {}{}", key,
                 posted->encounter_id, posted->replayed ? " (replayed)" : "");
  } else if (fate == PostFate::kReject) {
    spdlog::error("robot: spool: daemon rejected {}: {}", key,
                  Describe(posted.error()));
    done = Reject(key, Describe(posted.error()));
    ++stats.rejected;
  } else {
    stats.last_error = Describe(posted.error());
    const int status = posted.error().http_status;
    stats.auth_failed = status == 401 || status == 403;
  }
  if (!done.ok()) spdlog::error("robot: spool: {}", done.message());
  return fate;
}

FlushStats Spool::Flush(client::Client& client) {
  FlushStats stats;
  StatusOr<std::vector<std::string>> keys = Pending();
  if (!keys.ok()) {
    stats.last_error = keys.status().ToString();
    return stats;
  }
  for (size_t i = 0; i < keys->size(); ++i) {
    const std::string& key = (*keys)[i];
    if (!Claim(key)) continue;  // being posted by its encounter right now
    const PostFate fate = FlushOne(client, key, stats);
    Release(key);
    if (fate == PostFate::kKeep) {
      // The daemon is down, busy or refusing the token: the rest would
      // fare no better.
      stats.kept += static_cast<int>(keys->size() - i);
      break;
    }
  }
  return stats;
}

std::string NewEncounterKey(const std::string& robot_id) {
  std::string id;
  for (char c : robot_id) {
    if (id.size() < 64) id += Plain(c, false) ? c : '_';
  }
  if (id.empty() || !Plain(id[0], true)) id = "robot" + id;
  const std::time_t now =
      std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &utc);
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char nonce[17];
  std::snprintf(nonce, sizeof(nonce), "%016llx",
                static_cast<unsigned long long>(rng()));
  return id + "-" + stamp + "-" + nonce;
}

}  // namespace iom::robot
