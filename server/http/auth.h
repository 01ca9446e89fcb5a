// Bearer-token authentication: per-robot tokens with scopes, stored hashed.
//
// A tokens file has one token per line, `#` comments and blank lines:
//   # name        scope  token
//   robot-7       write
//   sha256:9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08
//   dev-laptop    admin  plain:correct-horse-battery   (development only)
// name is 1-64 characters of [A-Za-z0-9._-]; scope is read, write or admin;
// `sha256:<64 hex>` is HashToken(token) (what `iomd --hash-token` prints).
// `plain:` tokens are hashed at load; the plain text is not kept.
// Tokens are RFC 6750 token68 strings (A-Z a-z 0-9 - . _ ~ + /, then
// optional '=' padding), at most 4096 characters: what fits in a Bearer
// header. IOM_TOKENS holds the same as `name:scope:token,...` where token is
// either `sha256:<hex>` or the plain token.
//
// Authenticate() hashes the presented token with SHA-256 and compares it with
// every stored hash in constant time (CRYPTO_memcmp, no early exit), so the
// time taken says nothing about which or whether a token matched.
//
// Thread-safety: a TokenStore is immutable after loading; Authenticate() is
// safe to call concurrently. Loading functions are pure.
#ifndef IOM_SERVER_HTTP_AUTH_H_
#define IOM_SERVER_HTTP_AUTH_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"
#include "server/http/scope.h"

namespace iom::http {

struct Principal {
  std::string name;
  Scope scope = Scope::kNone;
};

class TokenStore {
 public:
  TokenStore() = default;

  // Adds a token given as "sha256:<hex>" or "plain:<token>". Fails on a bad
  // name or hash, a duplicate name, or a token already held by another name.
  Status Add(std::string_view name, Scope scope, std::string_view token_spec);
  // Adds every entry of `other` (e.g. IOM_TOKENS on top of the file).
  Status Merge(const TokenStore& other);

  std::optional<Principal> Authenticate(std::string_view bearer_token) const;

  size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  std::vector<std::string> names() const;

 private:
  struct Entry {
    std::string name;
    Scope scope;
    std::array<uint8_t, 32> hash;
  };
  Status AddHash(std::string_view name, Scope scope,
                 const std::array<uint8_t, 32>& hash);
  std::vector<Entry> entries_;
};

// "sha256:<64 lower-case hex>" of `token`.
std::string HashToken(std::string_view token);

// Parses tokens-file text; errors name `source` and the line number.
// Warnings (plain tokens) are appended to *warnings when it is not null.
StatusOr<TokenStore> ParseTokensText(std::string_view text,
                                     std::string_view source,
                                     std::vector<std::string>* warnings);
// Reads and parses a tokens file. A file readable by other users is loaded
// with a warning (hashes are not secrets, but plain: lines are).
StatusOr<TokenStore> LoadTokensFile(const std::string& path,
                                    std::vector<std::string>* warnings);
// Parses an IOM_TOKENS value ("name:scope:token,...").
StatusOr<TokenStore> ParseTokensEnv(std::string_view value);

// The token of an "Authorization: Bearer <token>" value: the scheme is
// case-insensitive and the token must be RFC 6750 token68 characters, at
// most 4096 of them. nullopt when the value is not a bearer credential.
std::optional<std::string_view> ParseBearer(std::string_view authorization);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_AUTH_H_
