// Whether the client of a request is still connected. cpp-httplib 0.11.4 gives a handler no
// handle on its connection (no Request::is_connection_closed, and a DataSink's is_writable()
// only says that the socket's send buffer has room, which stays true after the peer has
// gone). So the probe finds the connection's socket among the process's descriptors by the
// request's four addresses, which identify one open TCP connection, and looks at it without
// reading: end of stream, a reset or a hang-up mean the client has gone.
//
// The socket belongs to the cpp-httplib worker that runs the handler, which neither closes nor
// reuses it before the handler returns; so a probe is valid for the handler's lifetime only.
#pragma once

#include <chrono>
#include <string_view>

namespace tessera::server {

class ConnectionProbe {
  public:
    ConnectionProbe() = default;  // finds nothing: peer_gone() is always false

    // The socket whose local end is local_addr:local_port and whose peer is
    // remote_addr:remote_port (numeric addresses, as cpp-httplib writes them).
    static ConnectionProbe find(std::string_view remote_addr, int remote_port,
                                std::string_view local_addr, int local_port);

    bool found() const { return fd_ >= 0; }

    // The peer closed or reset the connection (or half-closed it: a client that shuts its
    // sending side down is taken to be gone). Bytes it sent ahead (a pipelined request) are
    // left unread and do not count.
    bool peer_gone() const;

    // Ends the connection after an answer that left the request's body unread (a refusal
    // before the body, a body over the limit): this version of cpp-httplib would otherwise
    // read the rest of the body as the next request. Sends FIN, then reads and drops what the
    // client still sends for up to `linger` (so that closing does not reset the connection
    // before the client has read the answer), then shuts the reading side, which ends the
    // server's keep-alive loop on the connection. The descriptor stays open for its owner.
    void end_unread(std::chrono::milliseconds linger) const;

  private:
    explicit ConnectionProbe(int fd) : fd_(fd) {}
    int fd_ = -1;
};

}  // namespace tessera::server
