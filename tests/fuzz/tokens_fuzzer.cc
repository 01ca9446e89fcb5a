// Tokens files (--tokens-file), IOM_TOKENS values and Authorization
// headers. The input is split at the first NUL: the part before is the
// file/env text, the part after an Authorization header value.
// Properties: a store that loads authenticates a presented bearer token
// only as a principal it holds, and a plain: token in the file
// authenticates as its own name.
#include <string_view>

#include "server/http/auth.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {
namespace {

void CheckStore(const http::TokenStore& store, std::string_view header) {
  const std::vector<std::string> names = store.names();
  IOM_FUZZ_CHECK(names.size() == store.size());
  std::optional<std::string_view> bearer = http::ParseBearer(header);
  if (!bearer) return;
  IOM_FUZZ_CHECK(bearer->size() <= 4096);
  std::optional<http::Principal> who = store.Authenticate(*bearer);
  if (who) {
    bool known = false;
    for (const std::string& n : names) known = known || n == who->name;
    IOM_FUZZ_CHECK(known);
  }
}

}  // namespace

int FuzzTokens(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t nul = input.find('\0');
  const std::string_view text = input.substr(0, nul);
  const std::string_view header = nul == std::string_view::npos
                                      ? std::string_view()
                                      : input.substr(nul + 1);
  std::vector<std::string> warnings;
  StatusOr<http::TokenStore> file =
      http::ParseTokensText(text, "fuzz", &warnings);
  if (file.ok()) CheckStore(*file, header);
  StatusOr<http::TokenStore> env = http::ParseTokensEnv(text);
  if (env.ok()) CheckStore(*env, header);
  if (file.ok() && env.ok()) {
    http::TokenStore merged = *file;
    if (merged.Merge(*env).ok()) CheckStore(merged, header);
  }
  // A token named in the file as plain: authenticates as that entry.
  if (file.ok() && header.size() > 7 && header.size() <= 200) {
    const std::string token(header.substr(0, header.find_first_of(" \t\n#")));
    http::TokenStore one;
    if (!token.empty() &&
        one.Add("fuzz-robot", http::Scope::kWrite, "plain:" + token).ok()) {
      std::optional<http::Principal> who = one.Authenticate(token);
      IOM_FUZZ_CHECK(who && who->name == "fuzz-robot");
    }
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzTokens)
