// render_bench: trace time and rays per second of scenes at a chosen size and thread counts,
// and the time to encode the image as PNG (on as many threads as the trace).
//
//   render_bench [--size WxH] [--threads 1,2] [--repeat N] [--samples N] [--fov DEG]
//                [--csv FILE] SCENE...
//
// SCENE is a JSON or NFF file, or terrain:N for the POV-Ray mesh bench's scene with a terrain
// of about N triangles (bench/terrain.h), built in memory. --samples and --fov override the
// scenes' camera samples and vertical field of view (to match a peer's settings). Each
// configuration is rendered `repeat` times after one warm-up; the table gives the best trace time
// (the library's own clock: tiles traced, no parsing, building or encoding) and the best PNG
// encoding time: on a shared machine the fastest run is the one least disturbed by others. The last
// column is the peak resident memory of the process so far.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "terrain.h"
#include "tessera/image_io.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace {

struct Options {
    int width = 1920, height = 1080;
    std::vector<int> threads{1, 2};
    int repeat = 3;
    int samples = 0;  // 0: as the scene says
    double fov = 0;   // 0: as the scene says
    std::string csv;
    std::vector<std::string> scenes;
};

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "render_bench: %s\nusage: render_bench [--size WxH] [--threads 1,2] "
                 "[--repeat N] [--samples N] [--fov DEG] [--csv FILE] SCENE...\n",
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
        } else if (a == "--fov") {
            o.fov = std::atof(value().c_str());
            if (!(o.fov > 0 && o.fov < 180)) usage("--fov wants degrees in (0, 180)");
        } else if (a == "--samples") {
            o.samples = std::atoi(value().c_str());
            if (o.samples < 1) usage("--samples wants a positive count");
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

tessera::Scene load(const std::string& path, const Options& o) {
    if (path.rfind("terrain:", 0) == 0) {
        return tessera::bench::terrain_scene(std::atol(path.c_str() + 8), o.width, o.height);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "render_bench: cannot read %s\n", path.c_str());
        std::exit(2);
    }
    std::stringstream text;
    text << in.rdbuf();
    auto scene = tessera::parse_scene_text(text.str(), path);
    if (!scene) {
        std::fprintf(stderr, "render_bench: %s: %s\n", path.c_str(), scene.error().message.c_str());
        std::exit(2);
    }
    return std::move(scene).value();
}

double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
    if (csv) {
        std::fprintf(csv,
                     "scene,width,height,threads,trace_ms,rays,mrays_per_s,build_ms,"
                     "png_ms,png_share,triangles,peak_rss_mb\n");
    }
    std::printf("%-18s %11s %7s %10s %12s %9s %9s %8s %7s %9s\n", "scene", "size", "threads",
                "trace ms", "rays", "Mrays/s", "build ms", "png ms", "png %", "peak MB");
    for (const std::string& path : o.scenes) {
        tessera::Scene scene = load(path, o);
        scene.image = {o.width, o.height};
        if (o.samples > 0) {
            scene.render.samples = o.samples;
            scene.render.adaptive.reset();
        }
        if (o.fov > 0) scene.camera.fov = o.fov;
        const tessera::World world(scene);
        const std::string name = path.substr(path.find_last_of('/') + 1);
        for (int threads : o.threads) {
            tessera::RenderOptions options;
            options.threads = threads;
            tessera::render(world, options);  // warm-up: caches, page faults, thread start
            double best = 1e300, best_png = 1e300;
            std::uint64_t rays = 0;
            for (int r = 0; r < o.repeat; ++r) {
                const tessera::RenderResult result = tessera::render(world, options);
                best = std::min(best, result.stats.ms);
                rays = result.stats.rays();
                const auto start = std::chrono::steady_clock::now();
                const auto png = tessera::encode_png(result.image, scene.render.transfer, threads);
                best_png = std::min(best_png, ms_since(start));
            }
            const double mrays = rays / best / 1e3;
            std::printf("%-18s %5dx%-5d %7d %10.1f %12llu %9.2f %9.1f %8.1f %6.1f%% %9.0f\n",
                        name.c_str(), o.width, o.height, threads, best,
                        static_cast<unsigned long long>(rays), mrays, world.info().build_ms,
                        best_png, 100 * best_png / best, peak_rss_mb());
            if (csv) {
                std::fprintf(
                    csv, "%s,%d,%d,%d,%.3f,%llu,%.3f,%.3f,%.3f,%.4f,%llu,%.1f\n", name.c_str(),
                    o.width, o.height, threads, best, static_cast<unsigned long long>(rays), mrays,
                    world.info().build_ms, best_png, best_png / best,
                    static_cast<unsigned long long>(world.info().triangles), peak_rss_mb());
            }
        }
    }
    if (csv) std::fclose(csv);
    return 0;
}
