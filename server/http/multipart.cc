#include "server/http/multipart.h"

#include <algorithm>
#include <optional>
#include <utility>

namespace iom::http {
namespace {

using Params = std::vector<std::pair<std::string, std::string>>;

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  }
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return s;
}

bool IsTokenChar(char c) {
  static constexpr std::string_view kSeparators = "()<>@,;:\\\"/[]?={} \t";
  return c > 32 && c < 127 && kSeparators.find(c) == std::string_view::npos;
}

// Parses a quoted-string starting at s[*pos] == '"'.
std::optional<std::string> QuotedString(std::string_view s, size_t* pos) {
  std::string out;
  for (size_t i = *pos + 1; i < s.size(); ++i) {
    if (s[i] == '"') {
      *pos = i + 1;
      return out;
    }
    if (s[i] == '\\' && i + 1 < s.size()) ++i;
    if (s[i] == '\r' || s[i] == '\n') return std::nullopt;
    out += s[i];
  }
  return std::nullopt;
}

// `type; key=value; key="quoted"` -> (lower-case type, params with
// lower-case keys). Duplicate keys are an error: which one would count?
StatusOr<std::pair<std::string, Params>> ParseHeaderValue(
    std::string_view value, std::string_view what) {
  size_t semi = value.find(';');
  std::string type = Lower(Trim(value.substr(0, semi)));
  Params params;
  size_t pos = semi == std::string_view::npos ? value.size() : semi + 1;
  while (pos < value.size()) {
    while (pos < value.size() && (value[pos] == ' ' || value[pos] == '\t')) {
      ++pos;
    }
    size_t eq = value.find('=', pos);
    if (eq == std::string_view::npos) {
      return InvalidArgument("multipart: malformed parameter in " +
                             std::string(what));
    }
    std::string key = Lower(Trim(value.substr(pos, eq - pos)));
    std::string val;
    pos = eq + 1;
    if (pos < value.size() && value[pos] == '"') {
      auto quoted = QuotedString(value, &pos);
      if (!quoted) {
        return InvalidArgument("multipart: unterminated quoted string in " +
                               std::string(what));
      }
      val = std::move(*quoted);
    } else {
      size_t end = pos;
      while (end < value.size() && IsTokenChar(value[end])) ++end;
      val = std::string(value.substr(pos, end - pos));
      pos = end;
    }
    if (key.empty() || !std::all_of(key.begin(), key.end(), IsTokenChar)) {
      return InvalidArgument("multipart: bad parameter name in " +
                             std::string(what));
    }
    for (const auto& p : params) {
      if (p.first == key) {
        return InvalidArgument("multipart: duplicate parameter '" + key +
                               "' in " + std::string(what));
      }
    }
    params.emplace_back(std::move(key), std::move(val));
    while (pos < value.size() && (value[pos] == ' ' || value[pos] == '\t')) {
      ++pos;
    }
    if (pos == value.size()) break;
    if (value[pos] != ';') {
      return InvalidArgument("multipart: expected ';' in " + std::string(what));
    }
    ++pos;
  }
  return std::make_pair(std::move(type), std::move(params));
}

const std::string* Find(const Params& params, std::string_view key) {
  for (const auto& p : params) {
    if (p.first == key) return &p.second;
  }
  return nullptr;
}

bool IsBoundaryChar(char c) {
  static constexpr std::string_view kOther = "'()+_,-./:=? ";
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') ||
         (c >= 'A' && c <= 'Z') || kOther.find(c) != std::string_view::npos;
}

std::string PartName(size_t index) {
  return "multipart: part " + std::to_string(index + 1);
}

// Applies one part header line to *part.
Status ApplyPartHeader(std::string_view line, size_t index, bool* seen_cd,
                       MultipartPart* part) {
  size_t colon = line.find(':');
  if (colon == 0 || colon == std::string_view::npos ||
      !std::all_of(line.begin(), line.begin() + colon, IsTokenChar)) {
    return InvalidArgument(PartName(index) + " has a malformed header line");
  }
  std::string name = Lower(line.substr(0, colon));
  std::string_view value = Trim(line.substr(colon + 1));
  if (name == "content-disposition") {
    if (*seen_cd) {
      return InvalidArgument(PartName(index) +
                             " has two Content-Disposition headers");
    }
    *seen_cd = true;
    IOM_ASSIGN_OR_RETURN(auto parsed,
                         ParseHeaderValue(value, "Content-Disposition"));
    const std::string* field = Find(parsed.second, "name");
    if (parsed.first != "form-data" || !field || field->empty()) {
      return InvalidArgument(PartName(index) +
                             " needs Content-Disposition: form-data; name=...");
    }
    part->name = *field;
    if (const std::string* file = Find(parsed.second, "filename")) {
      part->filename = *file;
    }
  } else if (name == "content-type") {
    part->content_type = std::string(value);
  } else if (name == "content-transfer-encoding") {
    std::string cte = Lower(value);
    if (cte != "binary" && cte != "8bit" && cte != "7bit") {
      return Status(StatusCode::kUnsupportedMedia,
                    PartName(index) + " uses Content-Transfer-Encoding " +
                        std::string(value) + "; send the bytes as binary");
    }
  }
  return Status::Ok();
}

// Parses the header block starting at *pos (just after a delimiter line).
Status ParsePartHeaders(std::string_view body, size_t index,
                        const MultipartLimits& limits, size_t* pos,
                        MultipartPart* part) {
  size_t header_bytes = 0;
  bool seen_cd = false;
  for (;;) {
    size_t eol = body.find("\r\n", *pos);
    if (eol == std::string_view::npos) {
      return InvalidArgument(PartName(index) + " headers are not terminated");
    }
    std::string_view line = body.substr(*pos, eol - *pos);
    *pos = eol + 2;
    if (line.empty()) break;
    header_bytes += line.size() + 2;
    if (header_bytes > limits.max_part_header_bytes) {
      return InvalidArgument(PartName(index) + " headers exceed " +
                             std::to_string(limits.max_part_header_bytes) +
                             " bytes");
    }
    IOM_RETURN_IF_ERROR(ApplyPartHeader(line, index, &seen_cd, part));
  }
  if (!seen_cd) {
    return InvalidArgument(PartName(index) + " has no Content-Disposition");
  }
  return Status::Ok();
}

// After a delimiter: true at the closing "--", else consumes the optional
// transport padding and the CRLF that must follow.
StatusOr<bool> AfterDelimiter(std::string_view body, size_t* pos) {
  if (body.substr(*pos, 2) == "--") return true;
  while (*pos < body.size() && (body[*pos] == ' ' || body[*pos] == '\t')) {
    ++*pos;
  }
  if (body.substr(*pos, 2) != "\r\n") {
    return InvalidArgument("multipart: boundary line not followed by CRLF");
  }
  *pos += 2;
  return false;
}

}  // namespace

bool IsMultipartFormData(std::string_view content_type) {
  size_t semi = content_type.find(';');
  return Lower(Trim(content_type.substr(0, semi))) == "multipart/form-data";
}

StatusOr<std::string> MultipartBoundary(std::string_view content_type) {
  IOM_ASSIGN_OR_RETURN(auto parsed,
                       ParseHeaderValue(content_type, "Content-Type"));
  if (parsed.first != "multipart/form-data") {
    return Status(StatusCode::kUnsupportedMedia,
                  "multipart: Content-Type is not multipart/form-data");
  }
  const std::string* boundary = Find(parsed.second, "boundary");
  if (!boundary) {
    return InvalidArgument("multipart: Content-Type has no boundary");
  }
  if (boundary->empty() || boundary->size() > 70 || boundary->back() == ' ' ||
      !std::all_of(boundary->begin(), boundary->end(), IsBoundaryChar)) {
    return InvalidArgument(
        "multipart: boundary must be 1-70 characters of RFC 2046 bchars");
  }
  return *boundary;
}

StatusOr<std::vector<MultipartPart>> ParseMultipart(
    std::string_view content_type, std::string_view body,
    const MultipartLimits& limits) {
  IOM_ASSIGN_OR_RETURN(std::string boundary, MultipartBoundary(content_type));
  const std::string first = "--" + boundary;
  // The delimiter starts with CRLF, which no boundary contains, so matches
  // cannot overlap and the plain find below stays linear in the body size.
  const std::string delimiter = "\r\n" + first;
  if (body.substr(0, first.size()) != first) {
    return InvalidArgument("multipart: body does not start with the boundary");
  }
  size_t pos = first.size();
  std::vector<MultipartPart> parts;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool closing, AfterDelimiter(body, &pos));
    if (closing) break;
    if (parts.size() == limits.max_parts) {
      return InvalidArgument("multipart: more than " +
                             std::to_string(limits.max_parts) + " parts");
    }
    MultipartPart part;
    IOM_RETURN_IF_ERROR(
        ParsePartHeaders(body, parts.size(), limits, &pos, &part));
    size_t end = body.find(delimiter, pos);
    if (end == std::string_view::npos) {
      return InvalidArgument(PartName(parts.size()) +
                             " is not terminated by the boundary");
    }
    part.data = std::string(body.substr(pos, end - pos));
    parts.push_back(std::move(part));
    pos = end + delimiter.size();
  }
  if (parts.empty()) return InvalidArgument("multipart: no parts");
  return parts;
}

}  // namespace iom::http
