// accuracy_bench: render time and error against a reference image, for the speed-against-
// accuracy chart (bench/accuracy.py drives it).
//
//   accuracy_bench render [--threads N] [--repeat N] [--budget S] [--reference REF.pfm]
//                         [--region x,y,w,h] [--write OUT.pfm] [--csv FILE] SCENE...
//   accuracy_bench compare [--mirror] IMAGE REF
//
// render: each scene (JSON or NFF, rendered at the size it gives) is rendered once, and again
// while fewer than --repeat runs are done and their total trace time is under --budget
// seconds. The run kept is the one of least CPU time (all threads, the process's clock), since
// on a shared machine it is the one least disturbed; its wall time (the library's own clock:
// tiles traced, no parsing, building or encoding) is reported beside it. One CSV row per
// scene: times, samples, rays and, with --reference, the error metrics of
// bench/image_metrics.h and whether the image is bit-identical to the reference (for
// --region, to the same pixels of it). --write keeps the image as PFM (one scene only).
//
// compare: the metrics of IMAGE against REF, each a PFM or a 16-bit linear PNG such as POV-Ray
// writes with +FN16 File_Gamma=1 (POV-Ray's curve is measured against its own converged
// render); --mirror flips IMAGE left for right first.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "image_metrics.h"
#include "tessera/image_io.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/world.h"

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace {

using tessera::Image;

[[noreturn]] void fail(const std::string& why) {
    std::fprintf(stderr, "accuracy_bench: %s\n", why.c_str());
    std::exit(2);
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot read " + path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

Image read_pfm(const std::string& path) {
    auto image = tessera::decode_pfm(read_file(path));
    if (!image) fail(path + ": " + image.error());
    return std::move(image).value();
}

// A 16-bit PNG read as linear values in [0, 1] (v / 65535), or a PFM.
Image read_image(const std::string& path) {
    if (path.size() < 4 || path.substr(path.size() - 4) != ".png") return read_pfm(path);
    int w = 0, h = 0, channels = 0;
    stbi_us* data = stbi_load_16(path.c_str(), &w, &h, &channels, 3);
    if (data == nullptr) fail(path + ": " + stbi_failure_reason());
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const stbi_us* p = data + 3 * (static_cast<std::size_t>(y) * w + x);
            image.set(x, y, {p[0] / 65535.0, p[1] / 65535.0, p[2] / 65535.0});
        }
    stbi_image_free(data);
    return image;
}

// CPU time of the whole process, every thread: on a machine shared with other work it
// counts what the render did, not how long it waited for a core.
double process_cpu_s() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

struct RenderArgs {
    int threads = 2;
    int repeat = 3;
    double budget_s = 2;
    std::string reference, write, csv;
    std::optional<tessera::Region> region;
    std::vector<std::string> scenes;
};

int render_command(const RenderArgs& a) {
    std::optional<Image> reference;
    if (!a.reference.empty()) reference = read_pfm(a.reference);
    if (!a.write.empty() && a.scenes.size() != 1) fail("--write wants exactly one scene");
    std::FILE* csv = a.csv.empty() ? stdout : std::fopen(a.csv.c_str(), "w");
    if (!csv) fail("cannot write " + a.csv);
    std::fprintf(
        csv,
        "scene,width,height,threads,runs,time_s,cpu_s,samples,rays,shadow_rays,rmse,relmse,"
        "p99,identical\n");
    std::fflush(csv);
    for (const std::string& path : a.scenes) {
        auto parsed = tessera::parse_scene_text(read_file(path), path);
        if (!parsed) fail(path + ": " + parsed.error().message);
        const tessera::World world(parsed.value());
        tessera::RenderOptions options;
        options.threads = a.threads;
        options.region = a.region;
        tessera::RenderResult best;
        double total_s = 0, best_cpu_s = 0;
        int runs = 0;
        do {
            const double cpu0 = process_cpu_s();
            tessera::RenderResult r = tessera::render(world, options);
            const double cpu_s = process_cpu_s() - cpu0;
            total_s += r.stats.ms / 1000;
            if (runs == 0 || cpu_s < best_cpu_s) {
                best = std::move(r);
                best_cpu_s = cpu_s;
            }
            ++runs;
        } while (runs < a.repeat && total_s < a.budget_s);
        const auto& s = best.stats;
        std::string metrics = ",,,";
        if (reference) {
            const Image ref = a.region ? reference->crop(*a.region) : *reference;
            const auto m = tessera::bench::compare_images(best.image, ref);
            char text[128];
            std::snprintf(text, sizeof text, "%.9g,%.9g,%.9g,%d", m.rmse, m.relmse, m.p99,
                          best.image == ref ? 1 : 0);
            metrics = text;
        }
        std::fprintf(csv, "%s,%d,%d,%d,%d,%.6f,%.6f,%llu,%llu,%llu,%s\n", path.c_str(),
                     best.image.width(), best.image.height(), s.threads, runs, s.ms / 1000,
                     best_cpu_s, static_cast<unsigned long long>(s.samples),
                     static_cast<unsigned long long>(s.rays()),
                     static_cast<unsigned long long>(s.shadow_rays), metrics.c_str());
        std::fflush(csv);
        if (!a.write.empty()) {
            const auto bytes = tessera::encode_pfm(best.image);
            std::ofstream out(a.write, std::ios::binary);
            out.write(reinterpret_cast<const char*>(bytes.data()),
                      static_cast<std::streamsize>(bytes.size()));
            if (!out) fail("cannot write " + a.write);
        }
    }
    if (csv != stdout) std::fclose(csv);
    return 0;
}

int compare_command(int argc, char** argv) {
    bool mirror = false;
    std::vector<std::string> files;
    for (int i = 2; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--mirror") {
            mirror = true;
        } else {
            files.push_back(arg);
        }
    }
    if (files.size() != 2) fail("compare wants IMAGE REF");
    Image image = read_image(files[0]);
    if (mirror) image = tessera::bench::mirrored(image);
    const auto m = tessera::bench::compare_images(image, read_image(files[1]));
    std::printf("rmse,relmse,p99\n%.9g,%.9g,%.9g\n", m.rmse, m.relmse, m.p99);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string usage =
        "usage: accuracy_bench render [--threads N] [--repeat N] [--budget S] "
        "[--reference REF.pfm] [--region x,y,w,h] [--write OUT.pfm] [--csv FILE] SCENE...\n"
        "       accuracy_bench compare [--mirror] IMAGE REF";
    if (argc < 2) fail(usage);
    const std::string command = argv[1];
    try {
        if (command == "compare") return compare_command(argc, argv);
        if (command != "render") fail(usage);
        RenderArgs a;
        for (int i = 2; i < argc; ++i) {
            const std::string arg = argv[i];
            const auto value = [&]() -> std::string {
                if (i + 1 >= argc) fail("missing value after " + arg);
                return argv[++i];
            };
            if (arg == "--threads") {
                a.threads = std::atoi(value().c_str());
            } else if (arg == "--repeat") {
                a.repeat = std::max(1, std::atoi(value().c_str()));
            } else if (arg == "--budget") {
                a.budget_s = std::atof(value().c_str());
            } else if (arg == "--reference") {
                a.reference = value();
            } else if (arg == "--write") {
                a.write = value();
            } else if (arg == "--csv") {
                a.csv = value();
            } else if (arg == "--region") {
                tessera::Region r;
                if (std::sscanf(value().c_str(), "%d,%d,%d,%d", &r.x, &r.y, &r.width, &r.height) !=
                    4)
                    fail("--region wants x,y,w,h");
                a.region = r;
            } else if (!arg.empty() && arg[0] == '-') {
                fail("unknown option " + arg + "\n" + usage);
            } else {
                a.scenes.push_back(arg);
            }
        }
        if (a.scenes.empty()) fail("no scene given\n" + usage);
        return render_command(a);
    } catch (const std::exception& e) {
        fail(e.what());
    }
}
