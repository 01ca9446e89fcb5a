#include "server/http/auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace iom::http {
namespace {

constexpr size_t kMaxTokenBytes = 4096;

std::array<uint8_t, 32> Sha256(std::string_view data) {
  std::array<uint8_t, 32> out{};
  unsigned int len = 0;
  // EVP_Digest only fails on allocation failure; a zero hash then matches
  // nothing real.
  if (EVP_Digest(data.data(), data.size(), out.data(), &len, EVP_sha256(),
                 nullptr) != 1 ||
      len != out.size()) {
    out.fill(0);
  }
  return out;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::array<uint8_t, 32>> ParseHexHash(std::string_view hex) {
  if (hex.size() != 64) return std::nullopt;
  std::array<uint8_t, 32> out{};
  for (size_t i = 0; i < 32; ++i) {
    int hi = HexValue(hex[2 * i]), lo = HexValue(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out[i] = uint8_t(hi * 16 + lo);
  }
  return out;
}

bool ValidName(std::string_view name) {
  return !name.empty() && name.size() <= 64 &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                  (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
         });
}

bool IsToken68Char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
         (c >= '0' && c <= '9') || c == '-' || c == '.' || c == '_' ||
         c == '~' || c == '+' || c == '/';
}

// RFC 6750 token68: 1*( ALPHA / DIGIT / "-._~+/" ) *"=".
bool IsToken68(std::string_view token) {
  size_t end = token.size();
  while (end > 0 && token[end - 1] == '=') --end;
  return end > 0 && token.size() <= kMaxTokenBytes &&
         std::all_of(token.begin(), token.begin() + end, IsToken68Char);
}

// Splits a line on runs of spaces and tabs.
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

Status ParseLine(std::string_view line, TokenStore* store,
                 std::vector<std::string>* warnings, const std::string& where) {
  auto fields = Fields(line);
  if (fields.size() != 3) {
    return InvalidArgument(where + ": expected 'name scope sha256:<hex>'");
  }
  auto scope = ParseScope(fields[1]);
  if (!scope) {
    return InvalidArgument(where + ": scope must be read, write or admin");
  }
  if (fields[2].rfind("plain:", 0) == 0 && warnings) {
    warnings->push_back(where + ": token '" + std::string(fields[0]) +
                        "' is stored in plain text; use " +
                        "sha256:<hex> (iomd --hash-token) in production");
  }
  Status status = store->Add(fields[0], *scope, fields[2]);
  return status.ok() ? status : status.WithContext(where);
}

}  // namespace

std::string HashToken(std::string_view token) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "sha256:";
  for (uint8_t byte : Sha256(token)) {
    out += kHex[byte >> 4];
    out += kHex[byte & 15];
  }
  return out;
}

Status TokenStore::Add(std::string_view name, Scope scope,
                       std::string_view token_spec) {
  if (token_spec.rfind("sha256:", 0) == 0) {
    auto hash = ParseHexHash(token_spec.substr(7));
    if (!hash) {
      return InvalidArgument("token hash must be sha256: and 64 hex digits");
    }
    return AddHash(name, scope, *hash);
  }
  if (token_spec.rfind("plain:", 0) == 0) {
    std::string_view token = token_spec.substr(6);
    if (!IsToken68(token)) {
      return InvalidArgument(
          "plain token must be 1-4096 characters of A-Z a-z 0-9 - . _ ~ + / "
          "(then optional '=' padding)");
    }
    return AddHash(name, scope, Sha256(token));
  }
  return InvalidArgument("token must start with sha256: or plain:");
}

Status TokenStore::AddHash(std::string_view name, Scope scope,
                           const std::array<uint8_t, 32>& hash) {
  if (!ValidName(name)) {
    return InvalidArgument("token name must be 1-64 of [A-Za-z0-9._-]");
  }
  if (scope == Scope::kNone) return InvalidArgument("token needs a scope");
  for (const auto& e : entries_) {
    if (e.name == name) {
      return InvalidArgument("duplicate token name '" + std::string(name) +
                             "'");
    }
    if (e.hash == hash) {
      return InvalidArgument("token of '" + std::string(name) +
                             "' is the same as the token of '" + e.name + "'");
    }
  }
  entries_.push_back({std::string(name), scope, hash});
  return Status::Ok();
}

Status TokenStore::Merge(const TokenStore& other) {
  for (const auto& e : other.entries_) {
    IOM_RETURN_IF_ERROR(AddHash(e.name, e.scope, e.hash));
  }
  return Status::Ok();
}

std::optional<Principal> TokenStore::Authenticate(
    std::string_view bearer_token) const {
  if (bearer_token.empty() || bearer_token.size() > kMaxTokenBytes) {
    return std::nullopt;
  }
  const std::array<uint8_t, 32> hash = Sha256(bearer_token);
  // Compare against every entry and select without branching on the result,
  // so neither the match nor its position shows in the timing.
  size_t found = entries_.size();
  for (size_t i = 0; i < entries_.size(); ++i) {
    size_t equal =
        CRYPTO_memcmp(hash.data(), entries_[i].hash.data(), hash.size()) == 0;
    size_t mask = size_t{0} - equal;  // all ones on a match
    found = (i & mask) | (found & ~mask);
  }
  if (found == entries_.size()) return std::nullopt;
  return Principal{entries_[found].name, entries_[found].scope};
}

std::vector<std::string> TokenStore::names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.name);
  return out;
}

StatusOr<TokenStore> ParseTokensText(std::string_view text,
                                     std::string_view source,
                                     std::vector<std::string>* warnings) {
  TokenStore store;
  size_t line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    size_t hash = line.find('#');
    // Tokens and hashes never contain '#', so it always starts a comment.
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    if (Fields(line).empty()) continue;
    std::string where = std::string(source) + ":" + std::to_string(line_no);
    IOM_RETURN_IF_ERROR(ParseLine(line, &store, warnings, where));
  }
  return store;
}

StatusOr<TokenStore> LoadTokensFile(const std::string& path,
                                    std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open tokens file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Unavailable("cannot read tokens file " + path);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && (st.st_mode & S_IROTH) && warnings) {
    warnings->push_back("tokens file " + path +
                        " is readable by every user; chmod 600 it");
  }
  return ParseTokensText(text.str(), path, warnings);
}

StatusOr<TokenStore> ParseTokensEnv(std::string_view value) {
  TokenStore store;
  size_t index = 0;
  size_t pos = 0;
  while (pos <= value.size()) {
    size_t comma = value.find(',', pos);
    if (comma == std::string_view::npos) comma = value.size();
    std::string_view item = value.substr(pos, comma - pos);
    pos = comma + 1;
    ++index;
    if (item.empty()) continue;
    std::string where = "IOM_TOKENS entry " + std::to_string(index);
    size_t c1 = item.find(':');
    size_t c2 = c1 == std::string_view::npos ? c1 : item.find(':', c1 + 1);
    if (c2 == std::string_view::npos) {
      return InvalidArgument(where + ": expected name:scope:token");
    }
    auto scope = ParseScope(item.substr(c1 + 1, c2 - c1 - 1));
    if (!scope) {
      return InvalidArgument(where + ": scope must be read, write or admin");
    }
    std::string_view token = item.substr(c2 + 1);
    std::string spec = token.rfind("sha256:", 0) == 0
                           ? std::string(token)
                           : "plain:" + std::string(token);
    Status status = store.Add(item.substr(0, c1), *scope, spec);
    if (!status.ok()) return status.WithContext(where);
  }
  return store;
}

std::optional<std::string_view> ParseBearer(std::string_view authorization) {
  constexpr std::string_view kScheme = "bearer";
  if (authorization.size() <= kScheme.size() ||
      authorization[kScheme.size()] != ' ') {
    return std::nullopt;
  }
  for (size_t i = 0; i < kScheme.size(); ++i) {
    char c = authorization[i];
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (c != kScheme[i]) return std::nullopt;
  }
  std::string_view token = authorization.substr(kScheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (!IsToken68(token)) return std::nullopt;
  return token;
}

}  // namespace iom::http
