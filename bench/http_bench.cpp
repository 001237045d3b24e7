// http_bench: what HTTP costs on top of the renderer. Three measures (docs/http-api.md):
//   overhead    a small render (32x32) through POST /v1/render, against the same render
//               through the library in the same process (parse, build, trace, encode): the
//               median added latency, and the time beyond the server's own X-Render-Ms +
//               X-Encode-Ms (--overhead-only stops after this one, for bench/compare.py);
//   load        64x64 renders requested by N keep-alive clients for S seconds: requests per
//               second and latency percentiles;
//   big         a 1920x1080 render through HTTP, against the `tessera` CLI rendering the same
//               scene on this machine (wall time of the process, file written).
// The server runs in this process on port 0 (as tessera-server would, access log included,
// written to /dev/null), or is an external one (--url). It reports; it does not pass or fail.
#include <httplib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "http_api.h"
#include "malloc_policy.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

#ifndef TESSERA_SCENES_DIR
#define TESSERA_SCENES_DIR "scenes"
#endif
#ifndef TESSERA_CLI
#define TESSERA_CLI "tessera"
#endif

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p / 100 * v.size()));
    return v[i];
}

double median(std::vector<double> v) {
    return percentile(std::move(v), 50);
}

struct Args {
    std::string scene = std::string(TESSERA_SCENES_DIR) + "/whitted.json";
    std::string cli = TESSERA_CLI;
    std::string url;  // empty: a server in this process
    int threads = 0;  // tracing threads per render (server and library alike)
    int repeat = 200;
    double load_seconds = 10;
    int clients = 2;
    int big_width = 1920, big_height = 1080;
    int big_repeat = 3;
    bool overhead_only = false;  // --overhead-only: the first measure alone (bench/compare.py)
};

bool parse_size(const std::string& text, int& w, int& h) {
    return std::sscanf(text.c_str(), "%dx%d", &w, &h) == 2 && w > 0 && h > 0;
}

Args parse_args(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "http_bench: %s needs a value\n", flag.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (flag == "--scene") {
            a.scene = value();
        } else if (flag == "--cli") {
            a.cli = value();
        } else if (flag == "--url") {
            a.url = value();
        } else if (flag == "--threads") {
            a.threads = std::stoi(value());
        } else if (flag == "--repeat") {
            a.repeat = std::stoi(value());
        } else if (flag == "--load-seconds") {
            a.load_seconds = std::stod(value());
        } else if (flag == "--clients") {
            a.clients = std::stoi(value());
        } else if (flag == "--big") {
            if (!parse_size(value(), a.big_width, a.big_height)) {
                std::fprintf(stderr, "http_bench: --big WxH\n");
                std::exit(2);
            }
        } else if (flag == "--big-repeat") {
            a.big_repeat = std::stoi(value());
        } else if (flag == "--overhead-only") {
            a.overhead_only = true;
        } else {
            std::fprintf(
                stderr,
                "usage: http_bench [--scene FILE] [--threads N] [--repeat N]\n"
                "                  [--load-seconds S] [--clients N] [--big WxH]\n"
                "                  [--big-repeat N] [--cli PATH] [--url http://HOST:PORT]\n"
                "                  [--overhead-only]\n");
            std::exit(flag == "--help" ? 0 : 2);
        }
    }
    return a;
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in) {
        std::fprintf(stderr, "http_bench: cannot read %s\n", path.c_str());
        std::exit(1);
    }
    return text.str();
}

// The scene with its image resized.
std::string resized(const std::string& scene, int width, int height) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(scene);
    j["image"]["width"] = width;
    j["image"]["height"] = height;
    return j.dump();
}

// What the server does for one POST /v1/render, without HTTP.
std::size_t render_in_process(const std::string& scene_text, int threads) {
    const auto scene = tessera::parse_scene(scene_text);
    if (!scene) {
        std::fprintf(stderr, "http_bench: %s\n", scene.error().message.c_str());
        std::exit(1);
    }
    const tessera::World world(*scene);
    tessera::RenderOptions options;
    options.threads = threads;
    options.tile_size = 32;
    const tessera::RenderResult result = tessera::render(world, options);
    return tessera::encode(result.image, tessera::ImageFormat::png, scene->render.transfer).size();
}

httplib::Client make_client(const std::string& host, int port) {
    httplib::Client c(host, port);
    c.set_keep_alive(true);
    c.set_tcp_nodelay(true);
    c.set_read_timeout(std::chrono::seconds(600));
    return c;
}

// One POST /v1/render; exits on anything but 200 (a benchmark of errors measures nothing).
// Returns the server's own render and encode time (X-Render-Ms + X-Encode-Ms), in ms.
double post_render(httplib::Client& c, const std::string& scene) {
    auto res = c.Post("/v1/render", scene, "application/json");
    if (!res || res->status != 200) {
        std::fprintf(stderr, "http_bench: POST /v1/render: %s\n",
                     res ? (std::to_string(res->status) + " " + res->body).c_str()
                         : httplib::to_string(res.error()).c_str());
        std::exit(1);
    }
    return std::stod(res->get_header_value("X-Render-Ms")) +
           std::stod(res->get_header_value("X-Encode-Ms"));
}

void overhead(const Args& a, const std::string& host, int port, const std::string& scene) {
    const std::string small = resized(scene, 32, 32);
    auto client = make_client(host, port);
    for (int i = 0; i < 20; ++i) {  // warm-up: connections, caches, allocator
        render_in_process(small, a.threads);
        post_render(client, small);
    }
    std::vector<double> library, http, beyond;
    // Interleaved, so that drift of the machine falls on both alike.
    for (int i = 0; i < a.repeat; ++i) {
        auto start = Clock::now();
        render_in_process(small, a.threads);
        library.push_back(ms_since(start));
        start = Clock::now();
        const double own = post_render(client, small);
        http.push_back(ms_since(start));
        beyond.push_back(http.back() - own);
    }
    const double lib_median = median(library), http_median = median(http);
    std::printf(
        "overhead  32x32, %d renders each way: library median %.3f ms, HTTP median "
        "%.3f ms, added %.3f ms (p90 library %.3f, HTTP %.3f); HTTP beyond its X-Render-Ms + "
        "X-Encode-Ms: p50 %.3f ms, p90 %.3f ms\n",
        a.repeat, lib_median, http_median, http_median - lib_median, percentile(library, 90),
        percentile(http, 90), median(beyond), percentile(beyond, 90));
}

void load(const Args& a, const std::string& host, int port, const std::string& scene) {
    const std::string small = resized(scene, 64, 64);
    std::vector<std::vector<double>> latencies(static_cast<std::size_t>(a.clients));
    std::atomic<bool> stop{false};
    std::vector<std::thread> threads;
    const auto start = Clock::now();
    for (int t = 0; t < a.clients; ++t) {
        threads.emplace_back([&, t] {
            auto client = make_client(host, port);
            while (!stop.load()) {
                const auto begin = Clock::now();
                post_render(client, small);
                latencies[static_cast<std::size_t>(t)].push_back(ms_since(begin));
            }
        });
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(a.load_seconds));
    stop = true;
    for (auto& t : threads)
        t.join();
    const double seconds = ms_since(start) / 1000;
    std::vector<double> all;
    for (const auto& l : latencies)
        all.insert(all.end(), l.begin(), l.end());
    std::printf(
        "load      64x64, %d keep-alive clients, %.1f s: %zu requests, %.0f requests/s, "
        "latency p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
        a.clients, seconds, all.size(), static_cast<double>(all.size()) / seconds,
        percentile(all, 50), percentile(all, 99), percentile(all, 100));
}

// Wall time of `tessera render SCENE -o OUT` as a process.
double cli_ms(const Args& a, const std::string& scene_path, const std::string& out_path) {
    const auto start = Clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
        const std::string threads = std::to_string(a.threads);
        execl(a.cli.c_str(), a.cli.c_str(), "render", scene_path.c_str(), "-o", out_path.c_str(),
              "--threads", threads.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    const double ms = ms_since(start);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::fprintf(stderr, "http_bench: %s render failed (status %d)\n", a.cli.c_str(), status);
        std::exit(1);
    }
    return ms;
}

void big(const Args& a, const std::string& host, int port, const std::string& scene) {
    const std::string text = resized(scene, a.big_width, a.big_height);
    char dir_template[] = "/tmp/http_bench.XXXXXX";
    const std::string dir = mkdtemp(dir_template);
    const std::string scene_path = dir + "/scene.json", out_path = dir + "/out.png";
    std::ofstream(scene_path) << text;
    auto client = make_client(host, port);
    post_render(client, text);  // warm-up
    cli_ms(a, scene_path, out_path);
    std::vector<double> http, cli;
    for (int i = 0; i < a.big_repeat; ++i) {
        auto start = Clock::now();
        post_render(client, text);
        http.push_back(ms_since(start));
        cli.push_back(cli_ms(a, scene_path, out_path));
    }
    std::remove(out_path.c_str());
    std::remove(scene_path.c_str());
    rmdir(dir.c_str());
    const double h = median(http), c = median(cli);
    std::printf(
        "big       %dx%d, median of %d: HTTP %.1f ms, CLI %.1f ms, HTTP/CLI %.3f "
        "(%+.1f%%)\n",
        a.big_width, a.big_height, a.big_repeat, h, c, h / c, (h / c - 1) * 100);
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse_args(argc, argv);
    const std::string scene = read_file(a.scene);

    std::string host = "127.0.0.1";
    int port = 0;
    std::unique_ptr<tessera::server::HttpApi> server;
    if (a.url.empty()) {
        tessera::server::set_malloc_policy();  // as the server's main() does
        tessera::server::ServerOptions o;
        o.port = 0;
        o.threads = a.threads;
        o.max_concurrent = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        std::FILE* devnull = std::fopen("/dev/null", "w");
        server = std::make_unique<tessera::server::HttpApi>(
            o, tessera::server::Examples{}, [devnull](std::string_view line) {
                std::fwrite(line.data(), 1, line.size(), devnull);
                std::fflush(devnull);
            });
        const auto started = server->start();
        if (!started) {
            std::fprintf(stderr, "http_bench: %s\n", started.error().c_str());
            return 1;
        }
        port = *started;
    } else if (std::sscanf(a.url.c_str(), "http://%*[^:]:%d", &port) != 1) {
        std::fprintf(stderr, "http_bench: --url http://HOST:PORT\n");
        return 2;
    } else {
        host = a.url.substr(7, a.url.find(':', 7) - 7);
    }
    std::printf("http_bench: %s, %u hardware threads, tracing threads %d (0: all), server %s\n",
                a.scene.c_str(), std::thread::hardware_concurrency(), a.threads,
                a.url.empty() ? "in this process" : a.url.c_str());
    overhead(a, host, port, scene);
    if (a.overhead_only) return 0;
    load(a, host, port, scene);
    big(a, host, port, scene);
    return 0;
}
