#include "connection_probe.h"

#include <dirent.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <string>

namespace tessera::server {

namespace {

int port_of(const sockaddr_storage& a) {
    if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in&>(a).sin_port);
    if (a.ss_family == AF_INET6) return ntohs(reinterpret_cast<const sockaddr_in6&>(a).sin6_port);
    return -1;
}

// The numeric host, as cpp-httplib gets it (getnameinfo with NI_NUMERICHOST).
std::string host_of(const sockaddr_storage& a, socklen_t length) {
    char host[NI_MAXHOST];
    if (getnameinfo(reinterpret_cast<const sockaddr*>(&a), length, host, sizeof host, nullptr, 0,
                    NI_NUMERICHOST) != 0) {
        return {};
    }
    return host;
}

bool is_end(int fd, std::string_view local_addr, int local_port, std::string_view remote_addr,
            int remote_port) {
    sockaddr_storage local{}, peer{};
    socklen_t local_length = sizeof local, peer_length = sizeof peer;
    // Ports first: two cheap calls rule out nearly every descriptor.
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_length) != 0) return false;
    if (port_of(local) != local_port) return false;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &peer_length) != 0) return false;
    if (port_of(peer) != remote_port) return false;
    return host_of(peer, peer_length) == remote_addr && host_of(local, local_length) == local_addr;
}

}  // namespace

ConnectionProbe ConnectionProbe::find(std::string_view remote_addr, int remote_port,
                                      std::string_view local_addr, int local_port) {
    DIR* dir = opendir("/proc/self/fd");
    if (!dir) return {};
    int found = -1;
    while (const dirent* entry = readdir(dir)) {
        char* end = nullptr;
        const long fd = std::strtol(entry->d_name, &end, 10);
        if (end == entry->d_name || *end != '\0' || fd == dirfd(dir)) continue;
        if (is_end(static_cast<int>(fd), local_addr, local_port, remote_addr, remote_port)) {
            found = static_cast<int>(fd);
            break;
        }
    }
    closedir(dir);
    return ConnectionProbe(found);
}

bool ConnectionProbe::peer_gone() const {
    if (fd_ < 0) return false;
    pollfd p{fd_, POLLIN | POLLRDHUP, 0};
    if (poll(&p, 1, 0) <= 0) return false;
    if (p.revents & (POLLERR | POLLHUP | POLLRDHUP | POLLNVAL)) return true;
    if (p.revents & POLLIN) {
        char c;
        const ssize_t n = recv(fd_, &c, 1, MSG_PEEK | MSG_DONTWAIT);
        if (n == 0) return true;  // end of stream
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return true;
    }
    return false;
}

}  // namespace tessera::server

namespace tessera::server {

void ConnectionProbe::end_unread(std::chrono::milliseconds linger) const {
    if (fd_ < 0) return;
    ::shutdown(fd_, SHUT_WR);
    const auto deadline = std::chrono::steady_clock::now() + linger;
    char sink[16384];
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              deadline - std::chrono::steady_clock::now())
                              .count();
        if (left <= 0) break;
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, static_cast<int>(left)) <= 0) break;
        const ssize_t n = recv(fd_, sink, sizeof sink, MSG_DONTWAIT);
        if (n == 0) break;  // the client closed its side: done
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) break;
    }
    ::shutdown(fd_, SHUT_RD);
}

}  // namespace tessera::server
