#include "bounded_server.h"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>

#include "api_error.h"

namespace tessera::server {

namespace {

using Clock = std::chrono::steady_clock;

// How often a connection idle between requests looks whether the server is stopping.
constexpr int kIdleSliceMs = 100;

int to_ms(time_t sec, time_t usec) {
    return static_cast<int>(sec * 1000 + usec / 1000);
}

// Waits until `sock` is ready for `events`; false on a timeout or an error.
bool wait_ready(socket_t sock, short events, int timeout_ms) {
    pollfd p{sock, events, 0};
    int n;
    do {
        n = ::poll(&p, 1, std::max(timeout_ms, 0));
    } while (n < 0 && errno == EINTR);
    return n > 0 && (p.revents & (events | POLLHUP | POLLERR)) != 0;
}

void numeric_address(const sockaddr_storage& a, socklen_t length, std::string& ip, int& port) {
    // As cpp-httplib writes them (getnameinfo, NI_NUMERICHOST): ConnectionProbe matches them.
    char host[NI_MAXHOST];
    if (::getnameinfo(reinterpret_cast<const sockaddr*>(&a), length, host, sizeof host, nullptr, 0,
                      NI_NUMERICHOST) == 0) {
        ip = host;
    }
    if (a.ss_family == AF_INET) port = ntohs(reinterpret_cast<const sockaddr_in&>(a).sin_port);
    if (a.ss_family == AF_INET6) port = ntohs(reinterpret_cast<const sockaddr_in6&>(a).sin6_port);
}

// The connection's socket as cpp-httplib's SocketStream serves it (buffered reads, each read
// and write waiting at most its timeout), plus the bounds of the request being read.
class BoundedStream final : public httplib::Stream {
  public:
    BoundedStream(socket_t sock, const RequestBounds& bounds, int read_timeout_ms,
                  int write_timeout_ms)
        : sock_(sock),
          bounds_(bounds),
          read_timeout_ms_(read_timeout_ms),
          write_timeout_ms_(write_timeout_ms) {}

    // Waits for the next request's first byte, up to `idle_s`, and starts its bounds.
    bool next_request(time_t idle_s, const std::atomic<socket_t>& listener) {
        if (begin_ == end_) {
            const auto idle_end = Clock::now() + std::chrono::seconds(idle_s);
            while (!wait_ready(sock_, POLLIN, kIdleSliceMs)) {
                if (listener == INVALID_SOCKET || Clock::now() >= idle_end) return false;
            }
        }
        deadline_ = Clock::now() + bounds_.read_time;
        header_bytes_ = 0;
        written_ = 0;
        write_wait_left_ = bounds_.write_time;
        in_headers_ = true;
        return true;
    }
    void headers_done() { in_headers_ = false; }
    bool timed_out() const { return timed_out_; }
    bool headers_too_large() const { return headers_too_large_; }
    bool write_timed_out() const { return write_timed_out_; }
    Clock::time_point read_deadline() const { return deadline_; }
    // A request that broke a bound leaves the connection in an unknown place: it is ended.
    bool broken() const { return timed_out_ || headers_too_large_; }
    // Bytes of an answer written for the request.
    std::size_t written() const { return written_; }

    bool is_readable() const override {
        return begin_ != end_ || wait_ready(sock_, POLLIN, read_wait_ms());
    }
    bool is_writable() const override {
        return !write_timed_out_ && wait_ready(sock_, POLLOUT, write_timeout_ms_);
    }

    ssize_t read(char* ptr, std::size_t size) override {
        if (begin_ == end_ && !fill()) return -1;
        std::size_t n = std::min(size, end_ - begin_);
        if (in_headers_) {
            if (header_bytes_ + n > bounds_.header_bytes) {
                headers_too_large_ = true;
                return -1;
            }
            header_bytes_ += n;
        }
        std::memcpy(ptr, buffer_ + begin_, n);
        begin_ += n;
        return static_cast<ssize_t>(n);
    }

    // Sends what the socket takes now (never blocking in send(): a blocking send of a large
    // buffer would wait for a slow reader without any bound), waiting for room at most one
    // write timeout at a time and the answer's write time in all.
    ssize_t write(const char* ptr, std::size_t size) override {
        while (true) {
            ssize_t n;
            do {
                n = ::send(sock_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
            } while (n < 0 && errno == EINTR);
            if (n > 0) {
                written_ += static_cast<std::size_t>(n);
                return n;
            }
            if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) return -1;
            if (!wait_for_room()) return -1;
        }
    }

    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        sockaddr_storage a{};
        socklen_t length = sizeof a;
        if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &length) == 0)
            numeric_address(a, length, ip, port);
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        sockaddr_storage a{};
        socklen_t length = sizeof a;
        if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &length) == 0)
            numeric_address(a, length, ip, port);
    }
    socket_t socket() const override { return sock_; }

  private:
    // Waits until the socket takes bytes again, counting the wait against the answer's
    // write time; false when that (or one write's timeout) ran out.
    bool wait_for_room() {
        using std::chrono::milliseconds;
        const auto left = std::chrono::duration_cast<milliseconds>(write_wait_left_).count();
        if (write_timed_out_ || left <= 0) {
            write_timed_out_ = true;
            return false;
        }
        const auto start = Clock::now();
        const bool ready = wait_ready(
            sock_, POLLOUT, static_cast<int>(std::min<long long>(left, write_timeout_ms_)));
        write_wait_left_ -= Clock::now() - start;
        if (write_wait_left_ <= Clock::duration::zero()) write_timed_out_ = true;
        return ready && !write_timed_out_;
    }

    // A read waits for its timeout, but never past the request's deadline.
    int read_wait_ms() const {
        // Rounded up, so that a wait cut short by the deadline ends at or after it.
        const auto left =
            std::chrono::ceil<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
        return static_cast<int>(std::clamp<long long>(left, 0, read_timeout_ms_));
    }

    bool fill() {
        if (Clock::now() >= deadline_ || !wait_ready(sock_, POLLIN, read_wait_ms())) {
            if (Clock::now() >= deadline_) timed_out_ = true;
            return false;
        }
        ssize_t n;
        do {
            n = ::recv(sock_, buffer_, sizeof buffer_, 0);
        } while (n < 0 && errno == EINTR);
        if (n <= 0) return false;
        begin_ = 0;
        end_ = static_cast<std::size_t>(n);
        return true;
    }

    socket_t sock_;
    const RequestBounds& bounds_;
    int read_timeout_ms_;
    int write_timeout_ms_;
    Clock::time_point deadline_ = Clock::time_point::max();
    std::size_t header_bytes_ = 0;
    bool in_headers_ = true;
    bool timed_out_ = false;
    bool headers_too_large_ = false;
    bool write_timed_out_ = false;
    Clock::duration write_wait_left_{};
    std::size_t written_ = 0;
    char buffer_[CPPHTTPLIB_RECV_BUFSIZ];
    std::size_t begin_ = 0, end_ = 0;
};

thread_local BoundedStream* t_stream = nullptr;

// After the answer to a request cut off in the middle: closing with its bytes still unread
// would reset the connection, and the client could lose the answer. So the server ends its
// side, and drops what the client still sends for a moment, before it closes.
void linger(socket_t sock) {
    constexpr auto kLinger = std::chrono::milliseconds(1000);
    ::shutdown(sock, SHUT_WR);
    const auto end = Clock::now() + kLinger;
    char sink[16384];
    while (true) {
        const auto left = std::chrono::ceil<std::chrono::milliseconds>(end - Clock::now()).count();
        if (left <= 0 || !wait_ready(sock, POLLIN, static_cast<int>(left))) break;
        const ssize_t n = ::recv(sock, sink, sizeof sink, MSG_DONTWAIT);
        if (n == 0) break;  // the client closed its side: done
        if (n < 0 && errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) break;
    }
}

// The answer to a request that broke a bound where cpp-httplib gives up without one (in its
// request line): the error body of every other refusal, and the connection ends.
void write_last_words(BoundedStream& stream, const RequestBounds& bounds) {
    const ApiError error = stream.timed_out()
                               ? request_timeout(static_cast<int>(bounds.read_time.count()))
                               : headers_too_large(bounds.header_bytes);
    httplib::Response res;
    write_error(res, error);
    std::string text =
        "HTTP/1.1 " + std::to_string(error.status) +
        (error.status == 408 ? " Request Timeout" : " Request Header Fields Too Large") +
        "\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n";
    for (const auto& [name, value] : res.headers)
        text += name + ": " + value + "\r\n";
    text += "Content-Length: " + std::to_string(res.body.size()) + "\r\n\r\n" + res.body;
    stream.write(text.data(), text.size());
}

}  // namespace

void BoundedServer::headers_done() {
    if (t_stream) t_stream->headers_done();
}

bool BoundedServer::timed_out() {
    return t_stream && t_stream->timed_out();
}

bool BoundedServer::headers_too_large() {
    return t_stream && t_stream->headers_too_large();
}

Clock::time_point BoundedServer::read_deadline() {
    return t_stream ? t_stream->read_deadline() : Clock::time_point::max();
}

bool BoundedServer::write_timed_out() {
    return t_stream && t_stream->write_timed_out();
}

bool BoundedServer::process_and_close_socket(socket_t sock) {
    BoundedStream stream(sock, bounds_, to_ms(read_timeout_sec_, read_timeout_usec_),
                         to_ms(write_timeout_sec_, write_timeout_usec_));
    t_stream = &stream;
    bool ok = false;
    // cpp-httplib's loop: up to keep_alive_max_count_ requests, the last one answered with
    // "Connection: close", each waited for up to keep_alive_timeout_sec_.
    for (std::size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET;
         --left) {
        if (!stream.next_request(keep_alive_timeout_sec_, svr_sock_)) break;
        bool connection_closed = false;
        ok = process_request(stream, left == 1, connection_closed, nullptr);
        if (stream.broken() && stream.written() == 0) write_last_words(stream, bounds_);
        if (!ok || connection_closed || stream.broken() || stream.write_timed_out()) break;
    }
    t_stream = nullptr;
    if (stream.broken()) linger(sock);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ok;
}

}  // namespace tessera::server
