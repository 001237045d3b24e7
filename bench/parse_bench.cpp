// Reading a scene: the parse (JSON or NFF text to a validated Scene) and the build (Scene to
// World) on 1 and 2 threads, best of N, against nlohmann-json's own parse of the same text
// into a DOM (the peer: what the JSON reader cost before it read long strings itself).
//
//   parse_bench [--threads 1,2] [--repeat N] SCENE...
//
// The goal of issue 20: bench/heavy_scene.py's 1M-triangle terrain (37.6 MB) parsed and built
// in 0.5 s or less on 2 threads (docs/performance.md, "Reading a heavy scene").
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tessera/nff.h"
#include "tessera/world.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

[[noreturn]] void usage(const char* why) {
    std::fprintf(
        stderr, "parse_bench: %s\nusage: parse_bench [--threads 1,2] [--repeat N] SCENE...\n", why);
    std::exit(2);
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) usage(("cannot read " + path).c_str());
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<int> threads{1, 2};
    int repeat = 3;
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--threads" || a == "--repeat") && i + 1 >= argc) usage("a value is missing");
        if (a == "--threads") {
            threads.clear();
            std::stringstream list(argv[++i]);
            for (std::string t; std::getline(list, t, ',');)
                threads.push_back(std::atoi(t.c_str()));
        } else if (a == "--repeat") {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else if (!a.empty() && a[0] == '-') {
            usage(("unknown option " + a).c_str());
        } else {
            scenes.push_back(a);
        }
    }
    if (scenes.empty()) usage("no scene given");

    std::printf("%-22s %9s %8s %10s %9s %10s %12s %14s\n", "scene", "MB", "threads", "parse s",
                "MB/s", "build s", "parse+build", "nlohmann DOM s");
    for (const std::string& path : scenes) {
        const std::string text = read_file(path);
        const double mb = text.size() / 1e6;
        double peer = 1e300;
        for (int r = 0; r < repeat; ++r) {
            const auto start = Clock::now();
            const auto dom = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
            peer = std::min(peer, seconds_since(start));
            if (dom.is_discarded()) usage((path + ": not JSON").c_str());
        }
        for (const int t : threads) {
            double parse = 1e300, build = 1e300;
            for (int r = 0; r < repeat; ++r) {
                const auto start = Clock::now();
                auto scene = tessera::parse_valid_scene_text(text, path, t);
                parse = std::min(parse, seconds_since(start));
                if (!scene) usage((path + ": " + scene.error().message).c_str());
                const auto built = Clock::now();
                const tessera::World world(*scene, t);
                build = std::min(build, seconds_since(built));
            }
            const std::string name = path.substr(path.find_last_of('/') + 1);
            std::printf("%-22s %9.1f %8d %10.3f %9.0f %10.3f %12.3f %14.3f\n", name.c_str(), mb, t,
                        parse, mb / parse, build, parse + build, peer);
        }
    }
    return 0;
}
