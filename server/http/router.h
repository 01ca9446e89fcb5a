// Router: maps (method, path) to a registered route.
//
// Patterns are absolute paths whose segments are literals or `{name}`
// parameters; a parameter matches one segment of [A-Za-z0-9._-]+ other than
// "." and "..". When several patterns match a path, the most specific wins:
// comparing segment by segment, a literal beats a parameter. HEAD is served
// by the GET route unless a HEAD route exists. A path some pattern matches
// but not for the method gives kMethodNotAllowed with the Allow list.
//
// Thread-safety: Add() must not run concurrently with anything; Lookup() is
// const and safe to call concurrently once routes are added.
#ifndef IOM_SERVER_HTTP_ROUTER_H_
#define IOM_SERVER_HTTP_ROUTER_H_

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"
#include "server/http/message.h"

namespace iom::http {

struct Route {
  std::string method;
  std::string pattern;
  RouteOptions options;
  Handler handler;
};

class Router {
 public:
  enum class Outcome { kMatched, kNotFound, kMethodNotAllowed };
  struct Match {
    Outcome outcome = Outcome::kNotFound;
    const Route* route = nullptr;               // kMatched
    std::map<std::string, std::string> params;  // kMatched
    std::string allow;  // kMethodNotAllowed: "GET, HEAD, PUT"
  };

  // Fails on a malformed pattern, an unknown method, or a duplicate
  // (method, pattern).
  Status Add(Route route);
  Match Lookup(std::string_view method, std::string_view path) const;
  const std::vector<std::unique_ptr<Route>>& routes() const { return routes_; }

 private:
  struct Segment {
    bool param;
    std::string text;  // literal text or parameter name
  };
  struct Compiled {
    std::vector<Segment> segments;
    const Route* route;
  };
  static bool Matches(const Compiled& c,
                      const std::vector<std::string_view>& parts);
  static bool MoreSpecific(const Compiled& a, const Compiled& b);

  std::vector<std::unique_ptr<Route>> routes_;
  std::vector<Compiled> compiled_;
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_ROUTER_H_
