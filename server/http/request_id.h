// Request ids: every response carries X-Request-ID. A client-supplied id is
// echoed when it is sane (1-64 characters of [A-Za-z0-9._-], so it is safe in
// logs and headers); otherwise the server generates one.
//
// Thread-safety: safe to call concurrently (the generator is per thread).
#ifndef IOM_SERVER_HTTP_REQUEST_ID_H_
#define IOM_SERVER_HTTP_REQUEST_ID_H_

#include <optional>
#include <string>
#include <string_view>

namespace iom::http {

bool IsValidRequestId(std::string_view id);
// 32 random lower-case hex digits.
std::string GenerateRequestId();
// `client_id` when valid, else a generated id.
std::string ChooseRequestId(std::optional<std::string_view> client_id);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_REQUEST_ID_H_
