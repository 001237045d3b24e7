// render_bench: trace time and rays per second of scenes at a chosen size and thread counts.
//
//   render_bench [--size WxH] [--threads 1,2] [--repeat N] [--csv FILE] SCENE.json...
//
// Each configuration is rendered `repeat` times after one warm-up; the table gives the best
// trace time (the library's own clock: tiles traced, no parsing, building or encoding): on a
// shared machine the fastest run is the one least disturbed by others.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace {

struct Options {
    int width = 1920, height = 1080;
    std::vector<int> threads{1, 2};
    int repeat = 3;
    std::string csv;
    std::vector<std::string> scenes;
};

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "render_bench: %s\nusage: render_bench [--size WxH] [--threads 1,2] "
                 "[--repeat N] [--csv FILE] SCENE.json...\n",
                 why);
    std::exit(2);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(("missing value after " + a).c_str());
            return argv[++i];
        };
        if (a == "--size") {
            if (std::sscanf(value().c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 1 ||
                o.height < 1)
                usage("--size wants WxH");
        } else if (a == "--threads") {
            o.threads.clear();
            std::stringstream list(value());
            for (std::string t; std::getline(list, t, ',');)
                o.threads.push_back(std::atoi(t.c_str()));
            if (o.threads.empty() || *std::min_element(o.threads.begin(), o.threads.end()) < 1)
                usage("--threads wants a list of positive counts");
        } else if (a == "--repeat") {
            o.repeat = std::atoi(value().c_str());
            if (o.repeat < 1) usage("--repeat wants a positive count");
        } else if (a == "--csv") {
            o.csv = value();
        } else if (!a.empty() && a[0] == '-') {
            usage(("unknown option " + a).c_str());
        } else {
            o.scenes.push_back(a);
        }
    }
    if (o.scenes.empty()) usage("no scene given");
    return o;
}

tessera::Scene load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    auto scene = tessera::parse_scene(text.str());
    if (!scene) {
        std::fprintf(stderr, "render_bench: %s: %s\n", path.c_str(), scene.error().message.c_str());
        std::exit(2);
    }
    return std::move(scene).value();
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
    if (csv) std::fprintf(csv, "scene,width,height,threads,trace_ms,rays,mrays_per_s,build_ms\n");
    std::printf("%-16s %11s %7s %10s %12s %10s %9s\n", "scene", "size", "threads", "trace ms",
                "rays", "Mrays/s", "build ms");
    for (const std::string& path : o.scenes) {
        tessera::Scene scene = load(path);
        scene.image = {o.width, o.height};
        const tessera::World world(scene);
        const std::string name = path.substr(path.find_last_of('/') + 1);
        for (int threads : o.threads) {
            tessera::RenderOptions options;
            options.threads = threads;
            tessera::render(world, options);  // warm-up: caches, page faults, thread start
            std::vector<double> ms;
            std::uint64_t rays = 0;
            for (int r = 0; r < o.repeat; ++r) {
                const tessera::RenderResult result = tessera::render(world, options);
                ms.push_back(result.stats.ms);
                rays = result.stats.rays();
            }
            const double best = *std::min_element(ms.begin(), ms.end());
            const double mrays = rays / best / 1e3;
            std::printf("%-16s %5dx%-5d %7d %10.1f %12llu %10.2f %9.1f\n", name.c_str(), o.width,
                        o.height, threads, best, static_cast<unsigned long long>(rays), mrays,
                        world.info().build_ms);
            if (csv) {
                std::fprintf(csv, "%s,%d,%d,%d,%.3f,%llu,%.3f,%.3f\n", name.c_str(), o.width,
                             o.height, threads, best, static_cast<unsigned long long>(rays), mrays,
                             world.info().build_ms);
            }
        }
    }
    if (csv) std::fclose(csv);
    return 0;
}
