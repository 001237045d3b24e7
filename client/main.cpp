// tessera: the command-line client (docs/cli.md). Parses the command line, then runs one
// function per subcommand; each turns every failure into a message and an exit status.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cli_options.h"
#include "failure.h"
#include "interrupt.h"
#include "output_file.h"
#include "scene_input.h"
#include "tessera/image_io.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

void print_stats(const RenderStats& s, const WorldInfo& info, double encode_ms,
                 const Image& image) {
    const double rays_per_second = s.ms > 0 ? static_cast<double>(s.rays()) / (s.ms / 1000) : 0;
    std::fprintf(stderr,
                 "{\"ms\":%.3f,\"samples\":%llu,\"camera_rays\":%llu,\"camera_hits\":%llu,"
                 "\"shadow_rays\":%llu,\"reflection_rays\":%llu,\"refraction_rays\":%llu,"
                 "\"triangles_dropped\":%llu,\"rays\":%llu,\"rays_per_second\":%.0f,"
                 "\"build_ms\":%.3f,\"encode_ms\":%.3f,\"threads\":%d,\"width\":%d,"
                 "\"height\":%d}\n",
                 s.ms, static_cast<unsigned long long>(s.samples),
                 static_cast<unsigned long long>(s.camera_rays),
                 static_cast<unsigned long long>(s.camera_hits),
                 static_cast<unsigned long long>(s.shadow_rays),
                 static_cast<unsigned long long>(s.reflection_rays),
                 static_cast<unsigned long long>(s.refraction_rays),
                 static_cast<unsigned long long>(s.triangles_dropped),
                 static_cast<unsigned long long>(s.rays()), rays_per_second, info.build_ms,
                 encode_ms, s.threads, image.width(), image.height());
}

int run_render(const RenderArgs& args) {
    Scene scene = load_scene(args.scene);
    // Before the region check: the procedure makes the image a pixel larger each way.
    if (args.spd) scene = spd_procedure(std::move(scene));
    if (auto outside = check_region_fits(args, scene.image.width, scene.image.height)) {
        throw Failure{kExitUsage, "tessera render: " + *outside};
    }
    if (args.output == "-" && ::isatty(STDOUT_FILENO)) {
        throw Failure{kExitUsage,
                      "tessera render: not writing an image to a terminal; redirect standard "
                      "output or give -o FILE"};
    }
    // From before the temporary file exists until the commit, a signal only sets the flag,
    // so that the temporary is always removed.
    const InterruptGuard guard;
    OutputFile output(args.output);  // before the work: an unwritable path fails at once
    auto stop_if_interrupted = [&output] {
        if (InterruptGuard::signal() == 0) return;
        output.discard();
        die_of_signal(InterruptGuard::signal());
    };
    const World world = build_world(scene, args.scene);
    stop_if_interrupted();

    RenderOptions options;
    options.region = args.region;
    options.threads = args.threads;
    options.tile_size = args.tile_size;
    options.cancel = InterruptGuard::cancel_flag();
    const RenderResult result = render(world, options);
    stop_if_interrupted();

    const auto encode_start = std::chrono::steady_clock::now();
    const std::vector<std::uint8_t> bytes =
        encode(result.image, args.format, scene.render.transfer);
    const double encode_ms = ms_since(encode_start);
    stop_if_interrupted();
    output.commit(bytes);

    if (args.stats) {
        print_stats(result.stats, world.info(), encode_ms, result.image);
    }
    return 0;
}

int run_validate(const ValidateArgs& args) {
    const Scene scene = load_scene(args.scene);
    std::printf("%s: ok (%dx%d, %zu objects, %zu lights)\n", display_name(args.scene).c_str(),
                scene.image.width, scene.image.height, scene.objects.size(), scene.lights.size());
    return 0;
}

int run(const Command& command) {
    if (const auto* text = std::get_if<ShowText>(&command)) {
        std::fputs(text->text.c_str(), stdout);
        return 0;
    }
    if (const auto* render_args = std::get_if<RenderArgs>(&command))
        return run_render(*render_args);
    return run_validate(std::get<ValidateArgs>(command));
}

}  // namespace
}  // namespace tessera::client

int main(int argc, char** argv) {
    using namespace tessera::client;
    const std::vector<std::string_view> args(argv + 1, argv + argc);
    const auto command = parse_command_line(args);
    if (!command) {
        const UsageError& e = command.error();
        const std::string help =
            e.subcommand.empty() ? "tessera --help" : "tessera " + e.subcommand + " --help";
        std::fprintf(stderr, "%s\n(see '%s')\n", e.message.c_str(), help.c_str());
        return kExitUsage;
    }
    try {
        return run(*command);
    } catch (const Failure& f) {
        std::fprintf(stderr, "%s\n", f.message.c_str());
        return f.exit_code;
    } catch (const OutputError& e) {
        std::fprintf(stderr, "tessera: %s\n", e.what());
        return kExitFailed;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "tessera: out of memory\n");
        return kExitFailed;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "tessera: %s\n", e.what());
        return kExitFailed;
    }
}
