// render_distributed against servers that cannot be trusted (tiny httplib servers in this
// process): a gzip bomb, a PNG claiming 2^28 pixels, a body dripping a byte at a time, an
// error message full of terminal escapes; and servers that want a token.
#include <gtest/gtest.h>
#include <httplib.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include "tessera/client/distributed.h"
#include "tessera/image_io.h"
#include "tessera/region.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

using namespace std::chrono_literals;

const char* kScene = R"({
  "image": {"width": 16, "height": 16},
  "camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "fov": 40},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]
})";

Scene scene() {
    return parse_scene(kScene).value();
}

// The bytes a server would send for `region` of the scene.
std::string render_region(const Region& region) {
    const Scene s = scene();
    RenderOptions o;
    o.region = region;
    const auto bytes = encode(render(World(s), o).image, ImageFormat::png, s.render.transfer);
    return {bytes.begin(), bytes.end()};
}

// An httplib server on a free loopback port whose POST /v1/render is `handler`, and which
// says it keeps every scene (GET /v1/scenes/{id}: the 16x16 scene's JSON). `gate`, when
// given, sees every request first and answers it itself when it returns false. `stopping`
// turns true when the server goes, for handlers that would otherwise keep sending.
class FakeServer {
  public:
    using Handler = std::function<void(const httplib::Request&, httplib::Response&,
                                       const std::atomic<bool>& stopping)>;
    using Gate = std::function<bool(const httplib::Request&, httplib::Response&)>;
    explicit FakeServer(Handler handler, Gate gate = {})
        : handler_(std::move(handler)), gate_(std::move(gate)) {
        server_.Get(R"(/v1/scenes/([0-9a-f]+))",
                    [this](const httplib::Request& req, httplib::Response& res) {
                        ++requests_;
                        if (gate_ && !gate_(req, res)) return;
                        res.set_content(R"({"id": ")" + std::string(req.matches[1]) +
                                            R"(", "width": 16, "height": 16, "kept": true})",
                                        "application/json");
                    });
        server_.Post("/v1/render", [this](const httplib::Request& req, httplib::Response& res) {
            ++requests_;
            if (gate_ && !gate_(req, res)) return;
            handler_(req, res, stopping_);
        });
        port_ = server_.bind_to_any_port("127.0.0.1");
        thread_ = std::thread([this] { server_.listen_after_bind(); });
    }
    ~FakeServer() {
        stopping_ = true;
        server_.stop();
        thread_.join();
    }
    std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
    int requests() const { return requests_; }

  private:
    Handler handler_;
    Gate gate_;
    std::atomic<bool> stopping_{false};
    std::atomic<int> requests_{0};
    httplib::Server server_;
    int port_ = 0;
    std::thread thread_;
};

// One 16x16 tile, no retries: the first bad answer is the render's error.
DistributedOptions one_tile(const std::string& url) {
    DistributedOptions o;
    o.servers = {url};
    o.tile_size = 16;
    o.retries = 0;
    return o;
}

// `inflated` zero bytes, gzipped (about a thousandth of that).
std::string gzip_of_zeros(std::size_t inflated) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
    const std::string zeros(1 << 20, '\0');
    std::string out;
    char buf[1 << 16];
    for (std::size_t left = inflated; left > 0 || z.avail_in > 0;) {
        if (z.avail_in == 0) {
            const std::size_t n = std::min(left, zeros.size());
            z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(zeros.data()));
            z.avail_in = static_cast<uInt>(n);
            left -= n;
        }
        const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
        do {
            z.next_out = reinterpret_cast<Bytef*>(buf);
            z.avail_out = sizeof buf;
            deflate(&z, flush);
            out.append(buf, sizeof buf - z.avail_out);
        } while (z.avail_out == 0);
        if (flush == Z_FINISH) break;
    }
    deflateEnd(&z);
    return out;
}

void put_u32(std::string& out, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8)
        out += static_cast<char>((v >> s) & 0xff);
}

void put_chunk(std::string& png, const char* type, const std::string& data) {
    put_u32(png, static_cast<std::uint32_t>(data.size()));
    const std::string body = type + data;
    png += body;
    put_u32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                                  static_cast<uInt>(body.size()))));
}

// A valid-looking PNG of a few hundred bytes whose IHDR claims 16384 x 16384 RGB pixels.
std::string png_claiming_2_to_the_28_pixels() {
    std::string png("\x89PNG\r\n\x1a\n", 8), ihdr;
    put_u32(ihdr, 16384);
    put_u32(ihdr, 16384);
    ihdr += std::string("\x08\x02\x00\x00\x00", 5);
    put_chunk(png, "IHDR", ihdr);
    const std::string zeros(256, '\0');
    uLongf n = compressBound(zeros.size());
    std::string idat(n, '\0');
    compress(reinterpret_cast<Bytef*>(idat.data()), &n,
             reinterpret_cast<const Bytef*>(zeros.data()), zeros.size());
    idat.resize(n);
    put_chunk(png, "IDAT", idat);
    put_chunk(png, "IEND", "");
    return png;
}

TEST(HostileServer, AGzipBombIsCutOffAtTheTilesSize) {
    static const std::string bomb = gzip_of_zeros(std::size_t{256} << 20);  // 256 MiB inflated
    ASSERT_LT(bomb.size(), 1u << 20);
    FakeServer bad([](const httplib::Request&, httplib::Response& res, const std::atomic<bool>&) {
        res.set_header("Content-Encoding", "gzip");
        res.set_content(bomb, "image/png");
    });
    const auto start = std::chrono::steady_clock::now();
    const auto r = render_distributed(kScene, one_tile(bad.url()));
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("(after decompression), more than the tile can be"),
              std::string::npos)
        << r.error().message;
    // Inflating all 256 MiB would take far longer than the few kilobytes before the cut.
    EXPECT_LT(std::chrono::steady_clock::now() - start, 500ms);
}

TEST(HostileServer, AnAnswerLongerThanTheTileIsRefusedByItsLength) {
    FakeServer bad([](const httplib::Request&, httplib::Response& res, const std::atomic<bool>&) {
        res.set_content(std::string(std::size_t{8} << 20, 'x'), "image/png");
    });
    const auto r = render_distributed(kScene, one_tile(bad.url()));
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("an answer of 8388608 bytes, more than the tile can be"),
              std::string::npos)
        << r.error().message;
}

TEST(HostileServer, APngClaimingAHugeSizeIsRefusedBeforeDecoding) {
    FakeServer bad([](const httplib::Request&, httplib::Response& res, const std::atomic<bool>&) {
        res.set_content(png_claiming_2_to_the_28_pixels(), "image/png");
    });
    const auto r = render_distributed(kScene, one_tile(bad.url()));
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("a PNG of 16384x16384 pixels, not the 16x16 asked for"),
              std::string::npos)
        << r.error().message;
}

TEST(HostileServer, ADrippingBodyIsDroppedAtTheDeadline) {
    // 300 bytes, one every 100 ms: every read is quick, the whole takes 30 s.
    FakeServer slow(
        [](const httplib::Request&, httplib::Response& res, const std::atomic<bool>& stopping) {
            res.set_content_provider(
                300, "image/png", [&stopping](std::size_t, std::size_t, httplib::DataSink& sink) {
                    if (stopping) return false;
                    std::this_thread::sleep_for(100ms);
                    return sink.write("x", 1);
                });
        });
    DistributedOptions o = one_tile(slow.url());
    o.timeout_s = 1;
    const auto start = std::chrono::steady_clock::now();
    const auto r = render_distributed(kScene, o);
    const auto took = std::chrono::steady_clock::now() - start;
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("no whole answer within 1 s"), std::string::npos)
        << r.error().message;
    EXPECT_LT(took, 3s);
}

TEST(HostileServer, EscapesInAnErrorMessageArePrintedAsText) {
    FakeServer bad([](const httplib::Request&, httplib::Response& res, const std::atomic<bool>&) {
        res.status = 422;
        res.set_content(
            R"({"error": {"code": "invalid_scene", "message": "\u001b]0;owned\u0007\u001b[2J\u009b31mred\nfake line"}})",
            "application/json");
    });
    const auto r = render_distributed(kScene, one_tile(bad.url()));
    ASSERT_FALSE(r.has_value());
    const std::string& m = r.error().message;
    for (const unsigned char c : m) {
        EXPECT_TRUE(c >= 0x20 && c != 0x7f) << "control byte " << int(c) << " in: " << m;
    }
    EXPECT_NE(m.find("\\x1B]0;owned\\x07\\x1B[2J\\x9B31mred\\x0Afake line"), std::string::npos)
        << m;
}

// A server that wants "Authorization: Bearer right-token" on every request, and renders the
// tiles itself.
FakeServer::Gate needs_token(std::atomic<int>& authorized) {
    return [&authorized](const httplib::Request& req, httplib::Response& res) {
        if (req.get_header_value("Authorization") != "Bearer right-token") {
            res.status = 401;
            res.set_header("WWW-Authenticate", "Bearer");
            res.set_content(
                R"({"error": {"code": "unauthorized", "message": "a token is needed"}})",
                "application/json");
            return false;
        }
        ++authorized;
        return true;
    };
}

void renders_tiles(const httplib::Request& req, httplib::Response& res, const std::atomic<bool>&) {
    res.set_content(render_region(parse_region(req.get_param_value("region")).value()),
                    "image/png");
}

TEST(ServerToken, IsSentOnEveryRequest) {
    std::atomic<int> authorized{0};
    FakeServer server(renders_tiles, needs_token(authorized));
    DistributedOptions o;
    o.servers = {server.url()};
    o.tile_size = 8;
    o.token = "right-token";
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(authorized, 5);  // the scene's GET, and four tiles
    EXPECT_EQ(server.requests(), 5);
    EXPECT_EQ(std::string(r->image.begin(), r->image.end()), render_region({0, 0, 16, 16}));
}

TEST(ServerToken, NoneIsAClearFailureNamingTheServer) {
    std::atomic<int> authorized{0};
    FakeServer server(renders_tiles, needs_token(authorized));
    DistributedOptions o = one_tile(server.url());
    o.retries = 3;
    const auto r = render_distributed(kScene, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_FALSE(r.error().invalid_scene);
    EXPECT_EQ(r.error().message, "server " + server.url() +
                                     ": 401: the server needs a token (--token, or TESSERA_TOKEN)");
    EXPECT_EQ(server.requests(), 1);  // the scene's GET, not retried
}

TEST(ServerToken, AWrongOneIsRefusedAndNotPrinted) {
    std::atomic<int> authorized{0};
    FakeServer server(renders_tiles, needs_token(authorized));
    DistributedOptions o = one_tile(server.url());
    o.token = "wrong-token";
    const auto r = render_distributed(kScene, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().message,
              "server " + server.url() +
                  ": 401: the server refused the token (--token, or TESSERA_TOKEN)");
    EXPECT_EQ(r.error().message.find("wrong-token"), std::string::npos);
    EXPECT_EQ(authorized, 0);
}

}  // namespace
}  // namespace tessera::client
