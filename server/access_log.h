// One line per answered request, on standard error: when, who, method, target, status,
// bytes of the body, milliseconds from the request's headers to the answer's end; and with
// --token-file, which token asked (its fingerprint: tokens.h).
//   2026-12-12T21:40:01.123Z 127.0.0.1 POST /v1/render?format=pfm 200 12288B 2.41ms
//   2026-12-12T21:40:01.123Z 127.0.0.1 POST /v1/render 200 12288B 2.41ms token=3f2a9c1d
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace tessera::server {

struct AccessRecord {
    std::string_view remote;  // the client's address
    std::string_view method;
    std::string_view target;  // path and query as sent
    int status = 0;
    std::uint64_t bytes = 0;
    double ms = 0;
    // With --token-file: the fingerprint of the request's valid token, or "-" (never the
    // token). Empty: no field.
    std::string_view token = {};
};

// The line, without its newline. Characters of the target that could forge a line or a field
// (controls, spaces, non-ASCII) are written as %XX.
std::string format_access_line(const AccessRecord& record);

class AccessLog {
  public:
    using Sink = std::function<void(std::string_view line)>;

    // Each line goes to `sink` (with its newline); by default, standard error.
    explicit AccessLog(Sink sink = {});
    void write(const AccessRecord& record);

  private:
    std::mutex mutex_;  // one line at a time
    Sink sink_;
};

}  // namespace tessera::server
