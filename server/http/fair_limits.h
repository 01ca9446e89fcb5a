// Fair limits: per-address caps, so one host (a slowloris, a runaway
// client) cannot take every connection slot from the robots.
//
//   - connections per address (open, whatever they are doing),
//   - incomplete request heads per address (accepted and not yet sent a
//     whole head, or a keep-alive connection part way into its next head),
//   - requests in a worker per forwarded client address, for connections
//     from a trusted proxy (whose own address is exempt from the first two:
//     nginx multiplexes many clients over its address).
//
// X-Forwarded-For / X-Real-IP are read only on connections whose peer is in
// trusted_proxies; from anyone else they are ignored, so a client cannot
// escape its cap (or charge someone else's) by naming another address.
//
// Thread-safety: every method is safe to call concurrently.
#ifndef IOM_SERVER_HTTP_FAIR_LIMITS_H_
#define IOM_SERVER_HTTP_FAIR_LIMITS_H_

#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace iom::http {

class FairLimits {
 public:
  // A cap of 0 means no cap.
  FairLimits(size_t max_connections_per_address,
             size_t max_pending_heads_per_address,
             const std::vector<std::string>& trusted_proxies);

  bool IsTrustedProxy(const std::string& peer) const;

  // A new connection from `peer`: on success it counts as open and as an
  // incomplete head. Otherwise *reason names the cap it hit.
  bool AdmitConnection(const std::string& peer, std::string* reason);
  void ReleaseConnection(const std::string& peer);
  // A connection starts / stops waiting for the rest of a head.
  void BeginHead(const std::string& peer);
  void EndHead(const std::string& peer);

  // A complete head from a trusted proxy on behalf of `client`; false when
  // that client already has max_connections_per_address requests in work.
  bool AdmitForwarded(const std::string& client);
  void ReleaseForwarded(const std::string& client);

  // The client a request head speaks for: the rightmost X-Forwarded-For
  // entry that is not a trusted proxy (else X-Real-IP) when `peer` is a
  // trusted proxy and the entry is an IP address; `peer` otherwise.
  std::string ClientAddress(const std::string& peer,
                            std::string_view head) const;

  size_t pending_heads() const;

 private:
  static void Dec(std::unordered_map<std::string, size_t>& m,
                  const std::string& key);

  const size_t max_per_address_, max_pending_per_address_;
  const std::unordered_set<std::string> trusted_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, size_t> open_, pending_, forwarded_;
  size_t pending_total_ = 0;
};

// The value of header `name` (case-insensitive) in a raw request head, or
// empty. Only the first occurrence.
std::string_view HeadHeader(std::string_view head, std::string_view name);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_FAIR_LIMITS_H_
