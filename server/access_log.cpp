#include "access_log.h"

#include <chrono>
#include <cstdio>
#include <ctime>

namespace tessera::server {

namespace {

std::string utc_now() {
    const auto now = std::chrono::system_clock::now();
    const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() %
        1000;
    std::tm tm{};
    gmtime_r(&seconds, &tm);
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms));
    return buffer;
}

std::string escaped(std::string_view text) {
    static constexpr char kHex[] = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : text) {
        if (c <= 0x20 || c >= 0x7f) {
            out += '%';
            out += kHex[c >> 4];
            out += kHex[c & 15];
        } else {
            out += static_cast<char>(c);
        }
    }
    return out.empty() ? "-" : out;
}

}  // namespace

std::string format_access_line(const AccessRecord& r) {
    char tail[64];
    std::snprintf(tail, sizeof tail, " %d %lluB %.2fms", r.status,
                  static_cast<unsigned long long>(r.bytes), r.ms);
    std::string line = utc_now() + " " + escaped(r.remote) + " " + escaped(r.method) + " " +
                       escaped(r.target) + tail;
    if (!r.token.empty()) line += " token=" + escaped(r.token);
    return line;
}

AccessLog::AccessLog(Sink sink) : sink_(std::move(sink)) {
    if (!sink_) {
        sink_ = [](std::string_view line) {
            std::fwrite(line.data(), 1, line.size(), stderr);
            std::fflush(stderr);
        };
    }
}

void AccessLog::write(const AccessRecord& record) {
    const std::string line = format_access_line(record) + "\n";
    const std::lock_guard lock(mutex_);
    sink_(line);
}

}  // namespace tessera::server
