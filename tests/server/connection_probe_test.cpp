// Finding a connection's socket by its addresses, and seeing its peer go.
#include "connection_probe.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace tessera::server {
namespace {

// A TCP connection over loopback: the server's end, the client's end, and their ports.
struct Connection {
    int server = -1, client = -1;
    int server_port = 0, client_port = 0;

    Connection() {
        const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
        ::bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof a);
        ::listen(listener, 1);
        socklen_t length = sizeof a;
        ::getsockname(listener, reinterpret_cast<sockaddr*>(&a), &length);
        server_port = ntohs(a.sin_port);
        client = ::socket(AF_INET, SOCK_STREAM, 0);
        ::connect(client, reinterpret_cast<sockaddr*>(&a), sizeof a);
        server = ::accept(listener, nullptr, nullptr);
        ::close(listener);
        sockaddr_in c{};
        length = sizeof c;
        ::getsockname(client, reinterpret_cast<sockaddr*>(&c), &length);
        client_port = ntohs(c.sin_port);
    }
    ~Connection() {
        if (server >= 0) ::close(server);
        if (client >= 0) ::close(client);
    }
};

TEST(ConnectionProbe, FindsTheServerEndByItsAddresses) {
    Connection c;
    const auto probe =
        ConnectionProbe::find("127.0.0.1", c.client_port, "127.0.0.1", c.server_port);
    ASSERT_TRUE(probe.found());
    EXPECT_FALSE(probe.peer_gone());
    EXPECT_FALSE(
        ConnectionProbe::find("127.0.0.1", c.client_port + 1, "127.0.0.1", c.server_port).found());
}

TEST(ConnectionProbe, BytesSentAheadDoNotCountAsGone) {
    Connection c;
    const auto probe =
        ConnectionProbe::find("127.0.0.1", c.client_port, "127.0.0.1", c.server_port);
    ::send(c.client, "GET / HTTP/1.1\r\n", 16, 0);
    EXPECT_FALSE(probe.peer_gone());
    char buffer[32];
    EXPECT_EQ(::recv(c.server, buffer, sizeof buffer, MSG_DONTWAIT), 16);  // left unread
}

TEST(ConnectionProbe, SeesThePeerClose) {
    Connection c;
    const auto probe =
        ConnectionProbe::find("127.0.0.1", c.client_port, "127.0.0.1", c.server_port);
    ASSERT_TRUE(probe.found());
    ::close(c.client);
    c.client = -1;
    // The FIN arrives at once on loopback; polled, since no test asserts a time.
    bool gone = false;
    for (int i = 0; i < 2000 && !gone; ++i) {
        gone = probe.peer_gone();
        if (!gone) ::usleep(1000);
    }
    EXPECT_TRUE(gone);
}

TEST(ConnectionProbe, NotFoundMeansNeverGone) {
    EXPECT_FALSE(ConnectionProbe().peer_gone());
}

}  // namespace
}  // namespace tessera::server
