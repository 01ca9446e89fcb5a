#include "client/iomctl/output.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace iom::ctl {

using json = nlohmann::json;

int Fail(Context& ctx, const client::Error& error) {
  *ctx.err << "iomctl: " << error.ToString() << "\n";
  if (ctx.json) {
    json body = {{"code", error.code},
                 {"http_status", error.http_status},
                 {"message", error.message},
                 {"request_id", error.request_id},
                 {"retryable", error.retryable}};
    *ctx.out << json{{"error", body}}.dump(2, ' ', false,
                                           json::error_handler_t::replace)
             << "\n";
  }
  if (error.transport_failure()) return kCannotConnect;
  // Refused before sending (a malformed --server): the user's to fix.
  if (error.http_status == 0 && error.code == "invalid_argument") return kUsage;
  return kServerError;
}

int UsageError(Context& ctx, const std::string& message) {
  *ctx.err << "iomctl: " << message << "\n";
  return kUsage;
}

void PrintJson(Context& ctx, const std::string& json_text) {
  const json parsed = json::parse(json_text, nullptr, false);
  if (parsed.is_discarded()) {
    *ctx.out << json_text << "\n";
    return;
  }
  *ctx.out << parsed.dump(2, ' ', false, json::error_handler_t::replace)
           << "\n";
}

std::string Join(const client::Procedure& procedure) {
  if (procedure.empty()) return "-";
  std::string out;
  for (const std::string& op : procedure) {
    if (!out.empty()) out += ",";
    out += op;
  }
  return out;
}

std::string OrDash(const std::optional<std::string>& value) {
  return value && !value->empty() ? *value : "-";
}

std::string OrDash(const std::optional<int64_t>& value) {
  return value ? std::to_string(*value) : "-";
}

std::optional<std::string> ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return bytes.str();
}

Table::Table(std::vector<std::string> header) {
  rows_.push_back(std::move(header));
}

void Table::Add(std::vector<std::string> row) {
  row.resize(rows_[0].size());
  rows_.push_back(std::move(row));
}

void Table::Print(std::ostream& out) const {
  std::vector<size_t> width(rows_[0].size(), 0);
  for (const auto& row : rows_) {
    for (size_t i = 0; i < row.size(); ++i) {
      width[i] = std::max(width[i], row[i].size());
    }
  }
  for (const auto& row : rows_) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      line += row[i];
      if (i + 1 < row.size())
        line += std::string(width[i] - row[i].size() + 2, ' ');
    }
    out << line << "\n";
  }
}

}  // namespace iom::ctl
