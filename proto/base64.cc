#include "proto/base64.h"

#include <openssl/evp.h>

#include <climits>

namespace iom {
namespace {

// OpenSSL's EVP_DecodeBlock does the decoding; what it cannot do is done
// here, because the wire accepts more than it and must reject more than it:
//  - a "data:<mime>;base64," prefix (browsers' data URLs);
//  - ASCII whitespace anywhere (line-wrapped output of `base64`), where
//    EVP_DecodeBlock trims only the ends;
//  - unpadded input (its length need not be a multiple of 4);
//  - rejecting a non-canonical tail (non-zero bits in the last symbol's
//    padding), which EVP_DecodeBlock silently drops;
//  - the exact length: EVP_DecodeBlock counts '=' as decoded zero bytes.

bool IsSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// The 6-bit value of a base64 symbol, -1 if `c` is not one.
int SymbolValue(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// The symbols of `text` without whitespace and padding, checked.
StatusOr<std::string> Symbols(std::string_view text) {
  std::string symbols;
  symbols.reserve(text.size());
  size_t padding = 0;
  for (char c : text) {
    if (IsSpace(c)) continue;
    if (c == '=') {
      ++padding;
      continue;
    }
    if (SymbolValue(c) < 0 || padding > 0) {
      return InvalidArgument("base64: invalid character");
    }
    symbols += c;
  }
  const size_t tail = symbols.size() % 4;
  // A 1-symbol tail holds no whole byte; a 2- or 3-symbol tail's unused
  // low bits (4 or 2) must be zero, or two texts would decode alike.
  const int unused = tail == 2 ? 0x0f : tail == 3 ? 0x03 : 0;
  if (padding > 2 || tail == 1 ||
      (unused != 0 && (SymbolValue(symbols.back()) & unused) != 0)) {
    return InvalidArgument("base64: truncated or malformed tail");
  }
  return symbols;
}

}  // namespace

std::string Base64Encode(std::string_view bytes) {
  // EVP_EncodeBlock writes 4 symbols per 3 bytes, padded, and a NUL; it
  // takes an int length (request bodies are capped far below).
  std::string out((bytes.size() + 2) / 3 * 4 + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(
                                    bytes.data()),
                                static_cast<int>(bytes.size()));
  out.resize(static_cast<size_t>(n));
  return out;
}

StatusOr<std::string> Base64Decode(std::string_view text) {
  if (text.substr(0, 5) == "data:") {
    const size_t comma = text.find(',');
    if (comma == std::string_view::npos ||
        text.substr(0, comma).find(";base64") == std::string_view::npos) {
      return InvalidArgument("data URL without ;base64,");
    }
    text.remove_prefix(comma + 1);
  }
  IOM_ASSIGN_OR_RETURN(std::string symbols, Symbols(text));
  if (symbols.size() > static_cast<size_t>(INT_MAX) - 3) {
    return InvalidArgument("base64: input too large");
  }
  const size_t pad = (4 - symbols.size() % 4) % 4;
  symbols.append(pad, '=');
  std::string out(symbols.size() / 4 * 3, '\0');
  const int n = EVP_DecodeBlock(
      reinterpret_cast<unsigned char*>(out.data()),
      reinterpret_cast<const unsigned char*>(symbols.data()),
      static_cast<int>(symbols.size()));
  if (n < 0) return InvalidArgument("base64: invalid character");
  out.resize(static_cast<size_t>(n) - pad);
  return out;
}

}  // namespace iom
