// Scope: what a bearer token may do. Ordered: admin ⊃ write ⊃ read, so a
// route needing kRead accepts write and admin tokens too.
//
// Thread-safety: plain values and pure functions.
#ifndef IOM_SERVER_HTTP_SCOPE_H_
#define IOM_SERVER_HTTP_SCOPE_H_

#include <optional>
#include <string_view>

namespace iom::http {

enum class Scope { kNone = 0, kRead = 1, kWrite = 2, kAdmin = 3 };

// "none", "read", "write", "admin".
std::string_view ScopeName(Scope scope);
// Parses "read", "write" or "admin" (the scopes a token may hold).
std::optional<Scope> ParseScope(std::string_view name);
// True when a principal holding `granted` may use a route needing `required`.
inline bool ScopeAllows(Scope granted, Scope required) {
  return static_cast<int>(granted) >= static_cast<int>(required);
}

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_SCOPE_H_
