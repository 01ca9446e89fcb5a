#include "proto/base64.h"

#include <openssl/evp.h>

#include <array>
#include <climits>
#include <cstdint>
#include <cstring>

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

// What each byte is to the decoder: 0..63 the symbol's value, or one of
// the classes below. One table lookup per byte: bodies carry ~330 KB of
// base64 per encounter, and this scan runs on every byte of it.
constexpr int8_t kPad = 64;
constexpr int8_t kSpace = 65;
constexpr int8_t kBad = -1;

constexpr std::array<int8_t, 256> MakeClasses() {
  std::array<int8_t, 256> t{};
  for (size_t i = 0; i < t.size(); ++i) t[i] = kBad;
  for (int i = 0; i < 26; ++i) {
    t['A' + i] = static_cast<int8_t>(i);
    t['a' + i] = static_cast<int8_t>(26 + i);
  }
  for (int i = 0; i < 10; ++i) t['0' + i] = static_cast<int8_t>(52 + i);
  t['+'] = 62;
  t['/'] = 63;
  t['='] = kPad;
  for (char c : {' ', '\n', '\r', '\t'})
    t[static_cast<unsigned char>(c)] = kSpace;
  return t;
}

constexpr std::array<int8_t, 256> kClass = MakeClasses();

int8_t ClassOf(char c) { return kClass[static_cast<unsigned char>(c)]; }

// The symbols of `text` without whitespace and padding, checked: a view of
// `text` itself when it has no whitespace (what clients send: no copy),
// else of a compacted copy kept in `*storage`.
StatusOr<std::string_view> Symbols(std::string_view text,
                                   std::string* storage) {
  size_t padding = 0;
  bool spaces = false;
  for (char c : text) {
    const int8_t k = ClassOf(c);
    if (k >= 0 && k < kPad) {
      if (padding > 0) return InvalidArgument("base64: invalid character");
    } else if (k == kPad) {
      ++padding;
    } else if (k == kSpace) {
      spaces = true;
    } else {
      return InvalidArgument("base64: invalid character");
    }
  }
  std::string_view symbols = text.substr(0, text.size() - padding);
  if (spaces) {
    storage->reserve(text.size());
    for (char c : text) {
      const int8_t k = ClassOf(c);
      if (k >= 0 && k < kPad) storage->push_back(c);
    }
    symbols = *storage;
  }
  const size_t tail = symbols.size() % 4;
  // A 1-symbol tail holds no whole byte; a 2- or 3-symbol tail's unused
  // low bits (4 or 2) must be zero, or two texts would decode alike.
  const int unused = tail == 2 ? 0x0f : tail == 3 ? 0x03 : 0;
  if (padding > 2 || tail == 1 ||
      (unused != 0 && (ClassOf(symbols.back()) & unused) != 0)) {
    return InvalidArgument("base64: truncated or malformed tail");
  }
  return symbols;
}

}  // namespace

std::string Base64Encode(std::string_view bytes) {
  // EVP_EncodeBlock writes 4 symbols per 3 bytes, padded, and a NUL; it
  // takes an int length (request bodies are capped far below).
  std::string out((bytes.size() + 2) / 3 * 4 + 1, '\0');
  const int n =
      EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                      reinterpret_cast<const unsigned char*>(bytes.data()),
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
  std::string storage;
  IOM_ASSIGN_OR_RETURN(const std::string_view symbols, Symbols(text, &storage));
  if (symbols.size() > static_cast<size_t>(INT_MAX) - 3) {
    return InvalidArgument("base64: input too large");
  }
  // The whole quads straight from the text, then the tail padded to one.
  const size_t whole = symbols.size() / 4 * 4;
  const size_t tail = symbols.size() - whole;
  std::string out(whole / 4 * 3 + 3, '\0');
  auto* to = reinterpret_cast<unsigned char*>(out.data());
  const int n = EVP_DecodeBlock(
      to, reinterpret_cast<const unsigned char*>(symbols.data()),
      static_cast<int>(whole));
  if (n < 0) return InvalidArgument("base64: invalid character");
  size_t size = static_cast<size_t>(n);
  if (tail > 0) {
    unsigned char quad[4] = {'=', '=', '=', '='};
    std::memcpy(quad, symbols.data() + whole, tail);
    if (EVP_DecodeBlock(to + size, quad, 4) < 0) {
      return InvalidArgument("base64: invalid character");
    }
    size += tail - 1;  // 2 symbols hold 1 byte, 3 hold 2
  }
  out.resize(size);
  return out;
}

}  // namespace iom
