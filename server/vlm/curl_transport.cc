#include "server/vlm/curl_transport.h"

#include <curl/curl.h>

#include <algorithm>
#include <cctype>
#include <mutex>
#include <string_view>
#include <vector>

namespace iom::vlm {
namespace {

void GlobalInitOnce() {
  static std::once_flag once;
  // Not thread-safe itself, and must precede any easy handle.
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

struct Sink {
  std::string body;
  size_t cap = 0;
  bool too_large = false;
  std::string retry_after;
  std::string retry_after_ms;
};

size_t OnBody(char* data, size_t size, size_t nmemb, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const size_t n = size * nmemb;
  if (sink->body.size() + n > sink->cap) {
    sink->too_large = true;
    return 0;  // makes curl abort with CURLE_WRITE_ERROR
  }
  sink->body.append(data, n);
  return n;
}

bool HeaderIs(std::string_view line, std::string_view name) {
  if (line.size() <= name.size() || line[name.size()] != ':') return false;
  for (size_t i = 0; i < name.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(line[i])) != name[i]) {
      return false;
    }
  }
  return true;
}

std::string HeaderValue(std::string_view line, size_t name_len) {
  std::string_view v = line.substr(name_len + 1);
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t'))
    v.remove_prefix(1);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) {
    v.remove_suffix(1);
  }
  return std::string(v);
}

size_t OnHeader(char* data, size_t size, size_t nmemb, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const size_t n = size * nmemb;
  const std::string_view line(data, n);
  if (line.rfind("HTTP/", 0) == 0) {
    // A new response (after 100 Continue): forget the previous headers.
    sink->retry_after.clear();
    sink->retry_after_ms.clear();
  } else if (HeaderIs(line, "retry-after")) {
    sink->retry_after = HeaderValue(line, 11);
  } else if (HeaderIs(line, "retry-after-ms")) {
    sink->retry_after_ms = HeaderValue(line, 14);
  }
  return n;
}

TransportError Classify(CURLcode code, CURL* curl, const HttpRequest& req,
                        const Sink& sink) {
  switch (code) {
    case CURLE_COULDNT_CONNECT:
    case CURLE_COULDNT_RESOLVE_HOST:
    case CURLE_COULDNT_RESOLVE_PROXY:
      return TransportError::kConnect;
    case CURLE_FILESIZE_EXCEEDED:
      return TransportError::kTooLarge;
    case CURLE_WRITE_ERROR:
      return sink.too_large ? TransportError::kTooLarge
                            : TransportError::kOther;
    case CURLE_PARTIAL_FILE:
    case CURLE_RECV_ERROR:
    case CURLE_SEND_ERROR:
    case CURLE_GOT_NOTHING:
    case CURLE_WEIRD_SERVER_REPLY:
      return TransportError::kTruncated;
    case CURLE_OPERATION_TIMEDOUT: {
      curl_off_t total_us = 0, connect_us = 0;
      curl_easy_getinfo(curl, CURLINFO_TOTAL_TIME_T, &total_us);
      curl_easy_getinfo(curl, CURLINFO_CONNECT_TIME_T, &connect_us);
      // curl reports both kinds of timeout with one code; the elapsed time
      // tells the whole-attempt timeout from a low-speed abort.
      if (total_us / 1000 + 5 >= req.timeout_ms)
        return TransportError::kTimeout;
      if (connect_us == 0) return TransportError::kConnect;
      return TransportError::kStalled;
    }
    default:
      return TransportError::kOther;
  }
}

void SetOptions(CURL* curl, const HttpRequest& req, curl_slist* headers,
                Sink* sink, char* error_buffer) {
  curl_easy_setopt(curl, CURLOPT_URL, req.url.c_str());
  curl_easy_setopt(curl, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl, CURLOPT_TCP_NODELAY, 1L);
  curl_easy_setopt(curl, CURLOPT_TCP_KEEPALIVE, 1L);
  curl_easy_setopt(curl, CURLOPT_FOLLOWLOCATION, 0L);
  curl_easy_setopt(curl, CURLOPT_USERAGENT, "iom-vlm/1");
  curl_easy_setopt(curl, CURLOPT_ERRORBUFFER, error_buffer);
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
  if (req.method == HttpRequest::Method::kPost) {
    curl_easy_setopt(curl, CURLOPT_POST, 1L);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, req.body.data());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE,
                     static_cast<curl_off_t>(req.body.size()));
  } else {
    curl_easy_setopt(curl, CURLOPT_HTTPGET, 1L);
  }
  curl_easy_setopt(
      curl, CURLOPT_CONNECTTIMEOUT_MS,
      static_cast<long>(std::max<int64_t>(1, req.connect_timeout_ms)));
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS,
                   static_cast<long>(std::max<int64_t>(1, req.timeout_ms)));
  if (req.low_speed_time_s > 0) {
    curl_easy_setopt(curl, CURLOPT_LOW_SPEED_LIMIT,
                     static_cast<long>(req.low_speed_limit_bytes));
    curl_easy_setopt(curl, CURLOPT_LOW_SPEED_TIME,
                     static_cast<long>(req.low_speed_time_s));
  }
  curl_easy_setopt(curl, CURLOPT_MAXFILESIZE_LARGE,
                   static_cast<curl_off_t>(req.max_response_bytes));
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, OnBody);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, sink);
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION, OnHeader);
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, sink);
  if (req.proxy.has_value()) {
    curl_easy_setopt(curl, CURLOPT_PROXY, req.proxy->c_str());
  }
  if (!req.ca_file.empty()) {
    curl_easy_setopt(curl, CURLOPT_CAINFO, req.ca_file.c_str());
  }
}

}  // namespace

struct CurlTransport::Pool {
  std::mutex mu;
  std::vector<CURL*> idle;
  size_t max_idle = 8;

  CURL* Borrow() {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!idle.empty()) {
        CURL* curl = idle.back();
        idle.pop_back();
        return curl;
      }
    }
    return curl_easy_init();
  }

  void Return(CURL* curl) {
    // Drops the finished request's options, which point into its stack
    // frame, but keeps the handle's connection cache.
    curl_easy_reset(curl);
    std::lock_guard<std::mutex> lock(mu);
    if (idle.size() < max_idle) {
      idle.push_back(curl);
      return;
    }
    curl_easy_cleanup(curl);
  }
};

CurlTransport::CurlTransport(int max_idle_handles) : pool_(new Pool) {
  GlobalInitOnce();
  pool_->max_idle = static_cast<size_t>(std::max(max_idle_handles, 0));
}

CurlTransport::~CurlTransport() {
  for (CURL* curl : pool_->idle) curl_easy_cleanup(curl);
}

HttpResult CurlTransport::Send(const HttpRequest& req) {
  HttpResult result;
  CURL* curl = pool_->Borrow();
  if (curl == nullptr) {
    result.error = TransportError::kOther;
    result.error_message = "curl_easy_init failed";
    return result;
  }
  curl_slist* headers = nullptr;
  // An empty Expect disables the 100-continue round trip on large bodies.
  headers = curl_slist_append(headers, "Expect:");
  headers = curl_slist_append(headers, "Accept: application/json");
  for (const std::string& h : req.headers) {
    headers = curl_slist_append(headers, h.c_str());
  }
  Sink sink;
  sink.cap = req.max_response_bytes;
  char error_buffer[CURL_ERROR_SIZE] = {0};
  SetOptions(curl, req, headers, &sink, error_buffer);

  const CURLcode code = curl_easy_perform(curl);
  if (code == CURLE_OK) {
    long status = 0;
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
    result.status = static_cast<int>(status);
    result.body = std::move(sink.body);
    result.retry_after = std::move(sink.retry_after);
    result.retry_after_ms = std::move(sink.retry_after_ms);
  } else {
    result.error = Classify(code, curl, req, sink);
    result.error_message =
        error_buffer[0] != '\0' ? error_buffer : curl_easy_strerror(code);
  }
  curl_slist_free_all(headers);
  pool_->Return(curl);
  return result;
}

}  // namespace iom::vlm
