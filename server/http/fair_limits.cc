#include "server/http/fair_limits.h"

#include <arpa/inet.h>
#include <strings.h>

namespace iom::http {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return s;
}

bool IsIpAddress(std::string_view s) {
  if (s.empty() || s.size() >= INET6_ADDRSTRLEN) return false;
  const std::string text(s);
  unsigned char buf[sizeof(in6_addr)];
  return inet_pton(AF_INET, text.c_str(), buf) == 1 ||
         inet_pton(AF_INET6, text.c_str(), buf) == 1;
}

}  // namespace

std::string_view HeadHeader(std::string_view head, std::string_view name) {
  size_t pos = head.find('\n');  // skip the request line
  while (pos != std::string_view::npos && pos + 1 < head.size()) {
    const size_t start = pos + 1;
    const size_t end = head.find('\n', start);
    std::string_view line = head.substr(
        start, end == std::string_view::npos ? std::string_view::npos
                                             : end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) break;  // end of the head
    if (line.size() > name.size() && line[name.size()] == ':' &&
        strncasecmp(line.data(), name.data(), name.size()) == 0) {
      return Trim(line.substr(name.size() + 1));
    }
    pos = end;
  }
  return {};
}

FairLimits::FairLimits(size_t max_connections_per_address,
                       size_t max_pending_heads_per_address,
                       const std::vector<std::string>& trusted_proxies)
    : max_per_address_(max_connections_per_address),
      max_pending_per_address_(max_pending_heads_per_address),
      trusted_(trusted_proxies.begin(), trusted_proxies.end()) {}

bool FairLimits::IsTrustedProxy(const std::string& peer) const {
  return trusted_.count(peer) > 0;
}

void FairLimits::Dec(std::unordered_map<std::string, size_t>& m,
                     const std::string& key) {
  auto it = m.find(key);
  if (it == m.end()) return;
  if (--it->second == 0) m.erase(it);
}

bool FairLimits::AdmitConnection(const std::string& peer,
                                 std::string* reason) {
  std::lock_guard lock(mu_);
  if (!IsTrustedProxy(peer)) {
    if (max_per_address_ && open_[peer] >= max_per_address_) {
      *reason = "address_connection_limit";
      if (open_[peer] == 0) open_.erase(peer);
      return false;
    }
    if (max_pending_per_address_ && pending_[peer] >= max_pending_per_address_) {
      *reason = "address_pending_heads_limit";
      if (pending_[peer] == 0) pending_.erase(peer);
      return false;
    }
  }
  ++open_[peer];
  ++pending_[peer];
  ++pending_total_;
  return true;
}

void FairLimits::ReleaseConnection(const std::string& peer) {
  std::lock_guard lock(mu_);
  Dec(open_, peer);
}

void FairLimits::BeginHead(const std::string& peer) {
  std::lock_guard lock(mu_);
  ++pending_[peer];
  ++pending_total_;
}

void FairLimits::EndHead(const std::string& peer) {
  std::lock_guard lock(mu_);
  Dec(pending_, peer);
  if (pending_total_ > 0) --pending_total_;
}

bool FairLimits::AdmitForwarded(const std::string& client) {
  std::lock_guard lock(mu_);
  size_t& n = forwarded_[client];
  if (max_per_address_ && n >= max_per_address_) {
    if (n == 0) forwarded_.erase(client);
    return false;
  }
  ++n;
  return true;
}

void FairLimits::ReleaseForwarded(const std::string& client) {
  std::lock_guard lock(mu_);
  Dec(forwarded_, client);
}

std::string FairLimits::ClientAddress(const std::string& peer,
                                      std::string_view head) const {
  if (!IsTrustedProxy(peer)) return peer;
  std::string_view xff = HeadHeader(head, "X-Forwarded-For");
  // Right to left: each trusted proxy appended the address it saw.
  while (!xff.empty()) {
    const size_t comma = xff.rfind(',');
    std::string_view entry =
        Trim(comma == std::string_view::npos ? xff : xff.substr(comma + 1));
    xff = comma == std::string_view::npos ? std::string_view()
                                          : xff.substr(0, comma);
    if (!IsIpAddress(entry)) return peer;  // garbled: charge the proxy
    if (!IsTrustedProxy(std::string(entry))) return std::string(entry);
  }
  std::string_view real_ip = HeadHeader(head, "X-Real-IP");
  if (IsIpAddress(real_ip)) return std::string(real_ip);
  return peer;
}

size_t FairLimits::pending_heads() const {
  std::lock_guard lock(mu_);
  return pending_total_;
}

}  // namespace iom::http
