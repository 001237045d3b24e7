// tessera: the command-line client (docs/cli.md). Parses the command line, then runs one
// function per subcommand; each turns every failure into a message and an exit status.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cli_options.h"
#include "failure.h"
#include "interrupt.h"
#include "output_file.h"
#include "progress_bar.h"
#include "scene_input.h"
#include "tessera/client/batch_tile.h"
#include "tessera/client/distributed.h"
#include "tessera/client/stitch.h"
#include "tessera/client/terminal_text.h"
#include "tessera/image_io.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/tiles.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

// What reading the scene replaced or left out (tessera/scene.h, SceneWarning), one line each.
// A server's words are escaped: a hostile one must not write to the terminal (terminal_text.h).
void print_warnings(const std::string& scene_path, const std::vector<SceneWarning>& warnings,
                    bool from_server = false) {
    const std::string name = display_name(scene_path);
    for (const SceneWarning& w : warnings) {
        const std::string path = from_server ? escape_for_terminal(w.path) : w.path;
        const std::string message = from_server ? escape_for_terminal(w.message) : w.message;
        std::fprintf(stderr, "tessera: warning: %s: %s%s%s\n", name.c_str(), path.c_str(),
                     path.empty() ? "" : ": ", message.c_str());
    }
}

void print_warnings(const std::string& scene_path, const Scene& scene) {
    print_warnings(scene_path, scene.warnings);
}

void print_stats(const RenderStats& s, const WorldInfo& info, double encode_ms,
                 const Image& image) {
    const double rays_per_second = s.ms > 0 ? static_cast<double>(s.rays()) / (s.ms / 1000) : 0;
    std::fprintf(stderr,
                 "{\"ms\":%.3f,\"samples\":%llu,\"camera_rays\":%llu,\"camera_hits\":%llu,"
                 "\"shadow_rays\":%llu,\"reflection_rays\":%llu,\"refraction_rays\":%llu,"
                 "\"triangles_dropped\":%llu,\"normals_replaced\":%llu,\"rays\":%llu,"
                 "\"rays_per_second\":%.0f,"
                 "\"build_ms\":%.3f,\"encode_ms\":%.3f,\"threads\":%d,\"width\":%d,"
                 "\"height\":%d}\n",
                 s.ms, static_cast<unsigned long long>(s.samples),
                 static_cast<unsigned long long>(s.camera_rays),
                 static_cast<unsigned long long>(s.camera_hits),
                 static_cast<unsigned long long>(s.shadow_rays),
                 static_cast<unsigned long long>(s.reflection_rays),
                 static_cast<unsigned long long>(s.refraction_rays),
                 static_cast<unsigned long long>(s.triangles_dropped),
                 static_cast<unsigned long long>(s.normals_replaced),
                 static_cast<unsigned long long>(s.rays()), rays_per_second, info.build_ms,
                 encode_ms, s.threads, image.width(), image.height());
}

// Writes `bytes` atomically, dying of a signal that arrived first (the temporary removed).
void commit_unless_interrupted(OutputFile& output, const std::vector<std::uint8_t>& bytes) {
    if (InterruptGuard::signal() != 0) {
        output.discard();
        die_of_signal(InterruptGuard::signal());
    }
    output.commit(bytes);
}

// `text` as a JSON string's contents (a URL has no control characters: checked when parsed).
std::string json_text(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out;
}

void print_distributed_stats(const DistributedResult& r) {
    std::string servers;
    for (const ServerReport& s : r.servers) {
        servers += std::string(servers.empty() ? "" : ",") + "{\"url\":\"" + json_text(s.url) +
                   "\",\"tiles\":" + std::to_string(s.tiles) +
                   ",\"failures\":" + std::to_string(s.failures) +
                   ",\"uploads\":" + std::to_string(s.uploads) +
                   ",\"upload_bytes\":" + std::to_string(s.upload_bytes) +
                   ",\"request_bytes\":" + std::to_string(s.request_bytes) + "}";
    }
    std::fprintf(stderr,
                 "{\"ms\":%.3f,\"samples\":%llu,\"rays\":%llu,\"rays_per_second\":%.0f,"
                 "\"tiles\":%d,\"tile\":%d,\"retries\":%d,\"upload_s\":%.3f,\"build_s\":%.3f,"
                 "\"trace_s\":%.3f,\"encode_s\":%.3f,\"transfer_s\":%.3f,\"stitch_s\":%.3f,"
                 "\"width\":%d,\"height\":%d,\"servers\":[%s]}\n",
                 1000 * r.wall_s, static_cast<unsigned long long>(r.samples),
                 static_cast<unsigned long long>(r.rays),
                 r.wall_s > 0 ? static_cast<double>(r.rays) / r.wall_s : 0.0, r.tiles, r.tile_size,
                 r.retries, r.upload_s, r.build_s, r.trace_s, r.encode_s, r.transfer_s, r.stitch_s,
                 r.region.width, r.region.height, servers.c_str());
}

// What a render made, with the image's size and the region, for a batch tile's description.
struct Rendered {
    std::vector<std::uint8_t> bytes;
    int width = 0, height = 0;
    std::optional<Region> region;
};

// --region and --tiles checked against the image's size: the region to render, or why not.
Expected<std::optional<Region>, std::string> region_for(const RenderArgs& args, int width,
                                                        int height) {
    if (auto outside = check_region_fits(args, width, height)) return Unexpected{*outside};
    if (args.tiles && *args.tiles > height) {
        return Unexpected{"--tiles " + std::to_string(*args.tiles) +
                          ": more tiles than the image's " + std::to_string(height) + " rows"};
    }
    if (args.tiles)
        return std::optional<Region>(batch_tile(width, height, *args.tiles, *args.index));
    return args.region;
}

// The image (or tile) rendered over servers, from the scene's text alone: the servers parse
// it and say its size.
Rendered render_over_servers(const RenderArgs& args, const SceneForServers& scene) {
    DistributedOptions o;
    o.servers = args.servers;
    o.tile_size = args.tile_size;
    o.parallel = args.parallel;
    o.retries = args.retries;
    o.timeout_s = args.timeout_s;
    o.token = args.token;
    if (o.token.empty()) {
        if (const char* env = std::getenv("TESSERA_TOKEN"); env != nullptr && *env != '\0') {
            if (auto why = check_token("TESSERA_TOKEN", env)) {
                throw Failure{kExitUsage, "tessera render: " + *why};
            }
            o.token = env;
        }
    }
    o.format = args.format;
    o.allow_mixed_builds = args.allow_mixed_builds;
    o.choose_region = [&args](int width, int height) { return region_for(args, width, height); };
    o.cancel = InterruptGuard::cancel_flag();
    ProgressBar bar(!args.quiet);
    o.on_progress = [&bar](const DistributedProgress& p) {
        bar.update(p.tiles_done, p.tiles_total, p.rays, p.seconds);
    };
    auto result = render_distributed(scene.text, scene.files, o);
    bar.finish();
    if (!result) {
        if (InterruptGuard::signal() != 0) die_of_signal(InterruptGuard::signal());
        const DistributedError& e = result.error();
        throw Failure{e.invalid_scene || e.usage ? kExitUsage : kExitFailed,
                      "tessera render: " + e.message};
    }
    // The servers read the scene: their warnings are the ones a local render would print.
    print_warnings(args.scene, result->warnings, /*from_server=*/true);
    if (result->warnings_more > 0) {
        std::fprintf(stderr, "tessera: warning: %s: %llu more warnings the server did not list\n",
                     display_name(args.scene).c_str(),
                     static_cast<unsigned long long>(result->warnings_more));
    }
    // Retries are reported, not hidden: the image is complete, but servers failed.
    for (const std::string& line : result->retry_log) {
        std::fprintf(stderr, "tessera render: %s\n", line.c_str());
    }
    if (args.stats) print_distributed_stats(*result);
    return {std::move(result->image), result->width, result->height, result->region};
}

// The image (or tile) rendered here.
std::vector<std::uint8_t> render_here(const RenderArgs& args, const SceneInput& in,
                                      const std::optional<Region>& region) {
    const World world = build_world(in.scene, args.scene, args.threads);
    RenderOptions options;
    options.region = region;
    options.threads = args.threads;
    options.tile_size = args.tile_size;
    options.cancel = InterruptGuard::cancel_flag();
    ProgressBar bar(!args.quiet);
    const Region whole{0, 0, in.scene.scene().image.width, in.scene.scene().image.height};
    const int total = static_cast<int>(plan_tiles(region.value_or(whole), args.tile_size).size());
    const auto start = std::chrono::steady_clock::now();
    int done = 0;
    if (bar.enabled()) {
        options.on_tile = [&](const Region&, const Image&, std::uint64_t rays) {
            bar.update(++done, total, rays, ms_since(start) / 1000);
        };
    }
    const RenderResult result = render(world, options);
    if (InterruptGuard::signal() == 0) {
        bar.update(total, total, result.stats.rays(), result.stats.ms / 1000);
    }
    bar.finish();
    if (InterruptGuard::signal() != 0) return {};
    const auto encode_start = std::chrono::steady_clock::now();
    std::vector<std::uint8_t> bytes =
        encode(result.image, args.format, in.scene.scene().render.transfer, args.threads);
    if (args.stats) print_stats(result.stats, world.info(), ms_since(encode_start), result.image);
    return bytes;
}

int run_render(const RenderArgs& args) {
    if (args.spd && !args.servers.empty()) {
        throw Failure{kExitUsage, "tessera render: --spd renders on this machine (no --server)"};
    }
    // Here the scene is parsed and checked before any work; over servers it is only read: the
    // servers validate it and say its size.
    std::optional<SceneInput> in;
    SceneForServers text;
    int width = 0, height = 0;
    std::optional<Region> region;
    if (args.servers.empty()) {
        in = load_scene(args.scene, args.threads);
        print_warnings(args.scene, in->scene.scene());
        if (args.spd) {
            // Before the region check: the procedure makes the image a pixel larger each way.
            auto spd = validated(spd_procedure(std::move(in->scene).release()));
            if (!spd) throw Failure{kExitUsage, describe(display_name(args.scene), spd.error())};
            in->scene = std::move(spd).value();
        }
        width = in->scene.scene().image.width;
        height = in->scene.scene().image.height;
        auto chosen = region_for(args, width, height);
        if (!chosen) throw Failure{kExitUsage, "tessera render: " + chosen.error()};
        region = *chosen;
    } else {
        text = read_scene_for_servers(args.scene, args.threads);
    }
    if (args.output == "-" && ::isatty(STDOUT_FILENO)) {
        throw Failure{kExitUsage,
                      "tessera render: not writing an image to a terminal; redirect standard "
                      "output or give -o FILE"};
    }
    // From before the temporary files exist until the commit, a signal only sets the flag,
    // so that the temporaries are always removed.
    const InterruptGuard guard;
    OutputFile output(args.output);  // before the work: an unwritable path fails at once
    std::optional<OutputFile> sidecar;
    if (args.tiles) sidecar.emplace(sidecar_path(args.output));
    std::vector<std::uint8_t> bytes;
    if (in) {
        bytes = render_here(args, *in, region);
    } else {
        Rendered r = render_over_servers(args, text);
        bytes = std::move(r.bytes);
        width = r.width;
        height = r.height;
        region = r.region;
    }
    commit_unless_interrupted(output, bytes);
    if (sidecar) {
        const TileIdentity id{scene_hash(in ? in->text : text.text),
                              *args.tiles,
                              *args.index,
                              width,
                              height,
                              *region,
                              args.format};
        const std::string json = to_json(id);
        commit_unless_interrupted(*sidecar, std::vector<std::uint8_t>(json.begin(), json.end()));
    }
    return 0;
}

int run_stitch(const StitchArgs& args) {
    const SceneInput in = load_scene(args.scene);
    print_warnings(args.scene, in.scene.scene());
    if (args.output == "-" && ::isatty(STDOUT_FILENO)) {
        throw Failure{kExitUsage, "tessera stitch: not writing an image to a terminal"};
    }
    const InterruptGuard guard;
    OutputFile output(args.output);
    auto bytes = stitch(in.text, in.scene.scene(), args.tiles, args.format);
    if (!bytes) throw Failure{kExitUsage, "tessera stitch: " + bytes.error()};
    commit_unless_interrupted(output, *bytes);
    return 0;
}

int run_validate(const ValidateArgs& args) {
    const SceneInput in = load_scene(args.scene);
    const Scene& scene = in.scene.scene();
    print_warnings(args.scene, scene);
    std::printf("%s: ok (%dx%d, %zu objects, %zu lights)\n", display_name(args.scene).c_str(),
                scene.image.width, scene.image.height, scene.objects.size(), scene.lights.size());
    return 0;
}

// The scene that frames a model, on standard output, naming the model by its path as given
// (relative to the working directory, where the scene is meant to be written).
int run_scene(const SceneArgs& args) {
    std::string reference = args.model;
    while (reference.starts_with("./"))
        reference.erase(0, 2);
    const bool outside = reference.starts_with("/") || reference == ".." ||
                         reference.starts_with("../") ||
                         reference.find("/../") != std::string::npos;
    if (outside) {
        throw Failure{kExitUsage,
                      "tessera scene: " + args.model +
                          ": a scene names its files by paths inside its own folder; run "
                          "tessera scene in a folder that holds the model (or above it)"};
    }
    std::vector<SceneWarning> warnings;
    const std::string text = framed_scene_text(args.model, reference, 0, &warnings);
    // Of the model itself: its pointer in the scene read to frame it is not the one written.
    for (SceneWarning& w : warnings)
        w.path.clear();
    print_warnings(args.model, warnings);
    std::fputs(text.c_str(), stdout);
    return std::fflush(stdout) == 0 ? 0 : kExitFailed;
}

int run(const Command& command) {
    if (const auto* text = std::get_if<ShowText>(&command)) {
        std::fputs(text->text.c_str(), stdout);
        return 0;
    }
    if (const auto* render_args = std::get_if<RenderArgs>(&command))
        return run_render(*render_args);
    if (const auto* stitch_args = std::get_if<StitchArgs>(&command))
        return run_stitch(*stitch_args);
    if (const auto* scene_args = std::get_if<SceneArgs>(&command)) return run_scene(*scene_args);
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
