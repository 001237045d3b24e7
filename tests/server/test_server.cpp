#include "test_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <sstream>

#include "charts.h"
#include "examples.h"

namespace tessera::server::test {

ServerOptions test_options() {
    ServerOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    o.threads = 1;
    o.max_concurrent = 2;
    o.max_queue = 4;
    o.max_streams = 4;
    o.examples_dir = TESSERA_SCENES_DIR;
    o.allowed_hosts = {"t"};  // the Host of the tests' raw requests (a loopback bind checks it)
    return o;
}

TestServer::TestServer(ServerOptions options) {
    auto examples = load_examples(options.examples_dir);
    EXPECT_TRUE(examples) << (examples ? "" : examples.error());
    Charts charts;
    if (!options.charts_dir.empty()) {
        auto loaded = load_charts(options.charts_dir);
        EXPECT_TRUE(loaded) << (loaded ? "" : loaded.error());
        if (loaded) charts = *loaded;
    }
    api_ = std::make_unique<HttpApi>(
        options, examples ? *examples : Examples{},
        [this](std::string_view line) {
            const std::lock_guard lock(log_mutex_);
            log_.emplace_back(line);
        },
        charts);
    const auto port = api_->start();
    EXPECT_TRUE(port) << (port ? "" : port.error());
    port_ = port ? *port : 0;
}

TestServer::~TestServer() {
    api_.reset();
}

httplib::Client TestServer::client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(std::chrono::seconds(10));
    c.set_read_timeout(std::chrono::seconds(60));
    c.set_write_timeout(std::chrono::seconds(60));
    c.set_tcp_nodelay(true);
    // One connection for all of a client's requests: they are then answered (and logged and
    // counted) one after the other, in order.
    c.set_keep_alive(true);
    return c;
}

std::vector<std::string> TestServer::log_lines() const {
    const std::lock_guard lock(log_mutex_);
    return log_;
}

std::string sphere_scene(int width, int height, int samples) {
    const nlohmann::json scene = {
        {"image", {{"width", width}, {"height", height}}},
        {"camera", {{"position", {0, 0, -4}}, {"look_at", {0, 0, 0}}, {"fov", 50}}},
        {"render", {{"samples", samples}, {"background", {0.2, 0.3, 0.4}}}},
        {"lights", {{{"type", "point"}, {"position", {-3, 4, -5}}}}},
        {"objects",
         {{{"type", "sphere"},
           {"center", {0, 0, 0}},
           {"radius", 1},
           {"material", {{"color", {0.9, 0.4, 0.2}}, {"specular", 0.5}}}}}},
    };
    return scene.dump();
}

std::string long_scene() {
    return sphere_scene(256, 256, 4096);
}

bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds limit) {
    // Sanitizer builds trace several times slower (tests/CMakeLists.txt sets the factor).
    const auto deadline = std::chrono::steady_clock::now() + limit * TESSERA_TEST_SLOWDOWN;
    while (std::chrono::steady_clock::now() < deadline) {
        if (condition()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return condition();
}

double metric(const TestServer& server, const std::string& sample) {
    auto res = server.client().Get("/metrics");
    if (!res || res->status != 200) return -1;
    std::istringstream lines(res->body);
    for (std::string line; std::getline(lines, line);) {
        if (line.size() > sample.size() && line.compare(0, sample.size(), sample) == 0 &&
            line[sample.size()] == ' ') {
            return std::stod(line.substr(sample.size() + 1));
        }
    }
    return -1;
}

nlohmann::json error_of(const httplib::Result& res) {
    if (!res) return nullptr;
    const auto body = nlohmann::json::parse(res->body, nullptr, false);
    if (body.is_discarded() || !body.is_object() || !body.contains("error")) return nullptr;
    return body["error"];
}

std::string raw_exchange(int port, const std::string& bytes, std::chrono::milliseconds wait) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        ::close(fd);
        return {};
    }
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(wait.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((wait.count() % 1000) * 1000);
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string answer;
    char buffer[4096];
    while (true) {
        const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
        if (n <= 0) break;
        answer.append(buffer, static_cast<std::size_t>(n));
        // One whole answer with a Content-Length is enough.
        const std::size_t end = answer.find("\r\n\r\n");
        const std::size_t cl = answer.find("Content-Length: ");
        if (end != std::string::npos && cl != std::string::npos && cl < end) {
            const std::size_t length = std::stoul(answer.substr(cl + 16));
            if (answer.size() >= end + 4 + length) break;
        }
    }
    ::close(fd);
    return answer;
}

std::pair<int, int> png_size(const std::string& png) {
    if (png.size() < 24 || png.compare(1, 3, "PNG") != 0) return {0, 0};
    auto be32 = [&](std::size_t at) {
        return (static_cast<unsigned char>(png[at]) << 24) |
               (static_cast<unsigned char>(png[at + 1]) << 16) |
               (static_cast<unsigned char>(png[at + 2]) << 8) |
               static_cast<unsigned char>(png[at + 3]);
    };
    return {be32(16), be32(20)};
}

std::vector<Event> parse_events(const std::string& text) {
    std::vector<Event> events;
    std::size_t start = 0;
    while (true) {
        const std::size_t end = text.find("\n\n", start);
        if (end == std::string::npos) break;
        std::istringstream block(text.substr(start, end - start));
        start = end + 2;
        Event e;
        bool any = false;
        for (std::string line; std::getline(block, line);) {
            if (line.empty() || line[0] == ':') continue;  // a comment (keep-alive)
            const std::size_t colon = line.find(": ");
            const std::string field = line.substr(0, colon);
            const std::string value = colon == std::string::npos ? "" : line.substr(colon + 2);
            any = true;
            if (field == "id") e.id = value;
            if (field == "event") e.name = value;
            if (field == "data") e.data = nlohmann::json::parse(value);
        }
        if (any) events.push_back(std::move(e));
    }
    return events;
}

std::vector<Event> read_events(const TestServer& server, const std::string& job_id,
                               const httplib::Headers& headers) {
    std::string text;
    auto res = server.client().Get(("/v1/jobs/" + job_id + "/events").c_str(), headers,
                                   [&](const char* data, std::size_t length) {
                                       text.append(data, length);
                                       return true;
                                   });
    EXPECT_TRUE(res) << httplib::to_string(res.error());
    if (res) {
        EXPECT_EQ(res->status, 200);
        EXPECT_EQ(res->get_header_value("Content-Type"), "text/event-stream");
    }
    return parse_events(text);
}

std::string submit_job(const TestServer& server, const std::string& scene,
                       const std::string& query) {
    auto res = server.client().Post(("/v1/jobs" + query).c_str(), scene, "application/json");
    EXPECT_TRUE(res);
    if (!res) return {};
    EXPECT_EQ(res->status, 202) << res->body;
    const auto body = nlohmann::json::parse(res->body, nullptr, false);
    if (body.is_discarded() || !body.contains("id")) return {};
    return body["id"].get<std::string>();
}

nlohmann::json wait_job(const TestServer& server, const std::string& id) {
    nlohmann::json status;
    EXPECT_TRUE(eventually([&] {
        auto res = server.client().Get(("/v1/jobs/" + id).c_str());
        if (!res || res->status != 200) return false;
        status = nlohmann::json::parse(res->body);
        const std::string state = status["state"];
        return state != "queued" && state != "running";
    })) << "job "
        << id << " did not end";
    return status;
}

}  // namespace tessera::server::test
