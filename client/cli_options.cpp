#include "cli_options.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <vector>

namespace tessera::client {

namespace {

// Kept in step with project(VERSION) in the top-level CMakeLists.txt.
constexpr std::string_view kVersion = "0.1.0";

constexpr std::string_view kProgramHelp =
    "tessera: renders a Tessera scene to an image on this machine.\n"
    "\n"
    "Usage:\n"
    "  tessera render SCENE -o OUT [--format png|pfm] [--region x,y,w,h]\n"
    "                 [--threads N] [--tile N] [--stats] [--quiet] [--spd]\n"
    "  tessera render SCENE -o OUT --server URL [--server URL ...]\n"
    "                 [--tile auto|N] [--parallel N] [--retries 3] [--timeout 600]\n"
    "                 [--token T] [--allow-mixed-builds]\n"
    "  tessera render SCENE --tiles N --index I -o TILE [--server URL]\n"
    "  tessera stitch SCENE -o OUT TILE...\n"
    "  tessera validate SCENE\n"
    "  tessera scene MODEL > scene.json\n"
    "  tessera COMMAND --help\n"
    "  tessera --help | --version\n"
    "\n"
    "Commands:\n"
    "  render     render SCENE to an image file, here or over servers\n"
    "  stitch     put tiles rendered with --tiles N --index I together\n"
    "  validate   check SCENE and report the first error\n"
    "  scene      write the scene that frames MODEL, for editing\n"
    "\n"
    "SCENE is a JSON scene file (docs/scene-format.md), an NFF file (docs/nff.md: a name\n"
    "ending in .nff, or text starting with an NFF entity), or - for standard input; or a\n"
    "model (.obj, .ply, ...), rendered framed: camera, key light and floor (tessera scene).\n"
    "Exit status: 0 done, 1 the work failed (unreadable input, unwritable output, out of\n"
    "memory), 2 bad usage or an invalid scene.\n";

constexpr std::string_view kStitchHelp =
    "Usage: tessera stitch SCENE -o OUT [--format png|pfm] TILE...\n"
    "\n"
    "Puts the tiles of SCENE rendered apart (tessera render SCENE --tiles N --index I -o TILE)\n"
    "together into OUT: the very bytes a one-piece render writes. Each tile's description\n"
    "is read from TILE.json beside it; a tile missing or given twice, or one of another\n"
    "scene, tiling, size or format, is refused (exit 2).\n"
    "\n"
    "Options:\n"
    "  -o, --output OUT     the image to write; - for standard output\n"
    "  --format png|pfm     default: pfm if OUT ends in .pfm, else png (as the tiles)\n"
    "  -h, --help           print this help\n";

constexpr std::string_view kRenderHelp =
    "Usage: tessera render SCENE -o OUT [options]\n"
    "\n"
    "Renders SCENE (a JSON or NFF file, or - for standard input) to OUT (or - for\n"
    "standard output). A file is written whole or not at all: to a temporary file beside\n"
    "OUT, renamed onto OUT once complete.\n"
    "\n"
    "Options:\n"
    "  -o, --output OUT     the image to write; - for standard output\n"
    "  --format png|pfm     png: 8-bit RGB through the scene's transfer curve; pfm: 32-bit\n"
    "                       float linear RGB (default: pfm if OUT ends in .pfm, else png)\n"
    "  --region x,y,w,h     render only this rectangle of the image (x, y: its top-left\n"
    "                       pixel, rows counted from the top); it must lie inside the image\n"
    "  --threads N          worker threads (default 0: one per hardware thread)\n"
    "  --tile N             side of the square tiles in pixels (default 32)\n"
    "  --stats              print one JSON object of render statistics to stderr at the end\n"
    "  --quiet              no progress bar (drawn on stderr only when it is a terminal)\n"
    "  --spd                the SPD test procedure, for comparing ray counts: the image one\n"
    "                       pixel larger each way (rays through the pixel corners), depth 5,\n"
    "                       no weight cut-off, one sample\n"
    "\n"
    "Over servers (tessera-server; one URL may be a load balancer in front of many):\n"
    "  --server URL         render on this server (http://host:port); repeatable\n"
    "  --tile auto|N        side of the tiles sent to the servers (default auto: from the\n"
    "                       requests in flight and the scene's cost, docs/distributed.md)\n"
    "  --parallel N         requests in flight in all (default two per server)\n"
    "  --retries N          further attempts for a tile that fails, each on another server\n"
    "                       where there is one (default 3)\n"
    "  --timeout S          seconds one tile's request may take in all (default 600)\n"
    "  --token T            sent as \"Authorization: Bearer T\" to servers started with\n"
    "                       --token-file (default: $TESSERA_TOKEN, which ps cannot show)\n"
    "  --allow-mixed-builds stitch tiles from servers of different versions or builds\n"
    "                       (refused by default: their bytes could differ)\n"
    "\n"
    "For a batch scheduler (one task a tile):\n"
    "  --tiles N --index I  render tile I (0-based) of N, bands of rows, to OUT; its\n"
    "                       description goes to OUT.json for tessera stitch\n"
    "  -h, --help           print this help\n";

constexpr std::string_view kSceneHelp =
    "Usage: tessera scene MODEL > scene.json\n"
    "\n"
    "Writes to standard output the scene a quick look renders (tessera render MODEL -o OUT):\n"
    "MODEL (an OBJ, PLY, ... file) framed by a camera at a three-quarter view of its\n"
    "bounding box, a key light and a floor under it. The scene names MODEL by its path as\n"
    "given, relative to the working directory: write the scene there, or edit the path.\n"
    "\n"
    "Options:\n"
    "  -h, --help           print this help\n";

constexpr std::string_view kValidateHelp =
    "Usage: tessera validate SCENE\n"
    "\n"
    "Reads SCENE (a JSON or NFF file, or - for standard input) and checks it as a render\n"
    "would. Prints \"SCENE: ok\" and exits 0 when it is valid; otherwise prints the first\n"
    "error, with its place (FILE:LINE:COLUMN for malformed JSON, the JSON Pointer of the\n"
    "value for a broken rule, FILE:LINE for NFF), and exits 2.\n"
    "\n"
    "Options:\n"
    "  -h, --help           print this help\n";

std::string quoted(std::string_view s) {
    std::string q = "'";  // not "'" + std::string(s): GCC 12 warns falsely (-Wrestrict)
    q += s;
    q += '\'';
    return q;
}

// Walks a subcommand's arguments: options (with their values, "--name value" or
// "--name=value") and positionals ("-" is a positional; after "--" everything is).
class ArgCursor {
  public:
    ArgCursor(std::span<const std::string_view> args, std::string prefix)
        : args_(args), prefix_(std::move(prefix)) {}

    bool done() const { return index_ >= args_.size(); }

    // Steps to the next argument, false at the end. An option has a name ("--tile") and,
    // when written --name=value, an inline value.
    bool next() {
        name_ = {};
        inline_value_.reset();
        if (!options_ended_ && !done() && args_[index_] == "--") {
            options_ended_ = true;
            ++index_;
        }
        if (done()) return false;
        const std::string_view arg = args_[index_++];
        positional_ = arg;
        if (options_ended_ || arg.size() < 2 || arg[0] != '-') return true;
        name_ = arg;
        if (arg.starts_with("--")) {
            if (const std::size_t eq = arg.find('='); eq != std::string_view::npos) {
                name_ = arg.substr(0, eq);
                inline_value_ = arg.substr(eq + 1);
            }
        }
        return true;
    }

    bool is_option() const { return !name_.empty(); }
    std::string_view name() const { return name_; }
    std::string_view positional() const { return positional_; }

    // The option's value: after '=', or the next argument whatever it looks like (so that
    // "-o -" works).
    Expected<std::string_view, UsageError> value() {
        if (inline_value_) return *inline_value_;
        if (done()) return error(std::string(name_) + " needs a value");
        return args_[index_++];
    }

    Expected<bool, UsageError> no_value() const {
        if (inline_value_) return error(std::string(name_) + " takes no value");
        return true;
    }

    Unexpected<UsageError> error(const std::string& message) const {
        return Unexpected{UsageError{prefix_ + ": " + message, subcommand()}};
    }

  private:
    std::string subcommand() const {
        const std::size_t space = prefix_.find(' ');
        return space == std::string::npos ? "" : prefix_.substr(space + 1);
    }

    std::span<const std::string_view> args_;
    std::string prefix_;  // "tessera render"
    std::size_t index_ = 0;
    bool options_ended_ = false;
    std::string_view name_;
    std::string_view positional_;
    std::optional<std::string_view> inline_value_;
};

// A decimal integer in [low, high], or the reason it is not, naming the flag.
Expected<int, std::string> parse_int(std::string_view flag, std::string_view text, int low,
                                     int high) {
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    const std::string head = std::string(flag) + " " + std::string(text) + ": ";
    if (ec == std::errc::result_out_of_range) {
        return Unexpected{head + "must be between " + std::to_string(low) + " and " +
                          std::to_string(high)};
    }
    if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
        return Unexpected{head + "not an integer"};
    }
    if (value < low || value > high) {
        return Unexpected{head + "must be between " + std::to_string(low) + " and " +
                          std::to_string(high)};
    }
    return value;
}

Expected<ImageFormat, std::string> parse_format(std::string_view text) {
    if (text == "png") return ImageFormat::png;
    if (text == "pfm") return ImageFormat::pfm;
    return Unexpected{"--format " + std::string(text) + ": must be png or pfm"};
}

Expected<Command, UsageError> parse_render(std::span<const std::string_view> args) {
    ArgCursor in(args, "tessera render");
    RenderArgs r;
    std::optional<ImageFormat> format;
    bool have_output = false, have_threads = false, have_tile = false, have_spd = false,
         have_stats = false, have_parallel = false, have_retries = false, have_timeout = false,
         have_token = false, have_quiet = false, have_mixed = false;
    while (in.next()) {
        if (!in.is_option()) {
            if (!r.scene.empty()) {
                return in.error("more than one scene given (" + quoted(r.scene) + " and " +
                                quoted(in.positional()) + ")");
            }
            r.scene = std::string(in.positional());
            continue;
        }
        const std::string_view name = in.name();
        if (name == "-h" || name == "--help") return Command{ShowText{std::string(kRenderHelp)}};
        auto once = [&](bool& seen) -> std::optional<Unexpected<UsageError>> {
            if (seen) return in.error(std::string(name) + " given twice");
            seen = true;
            return std::nullopt;
        };
        if (name == "--stats") {
            if (auto ok = in.no_value(); !ok) return Unexpected{ok.error()};
            if (auto e = once(have_stats)) return *e;
            r.stats = true;
            continue;
        }
        if (name == "--quiet") {
            if (auto ok = in.no_value(); !ok) return Unexpected{ok.error()};
            if (auto e = once(have_quiet)) return *e;
            r.quiet = true;
            continue;
        }
        if (name == "--allow-mixed-builds") {
            if (auto ok = in.no_value(); !ok) return Unexpected{ok.error()};
            if (auto e = once(have_mixed)) return *e;
            r.allow_mixed_builds = true;
            continue;
        }
        if (name == "--spd") {
            if (auto ok = in.no_value(); !ok) return Unexpected{ok.error()};
            if (auto e = once(have_spd)) return *e;
            r.spd = true;
            continue;
        }
        if (name != "-o" && name != "--output" && name != "--format" && name != "--region" &&
            name != "--threads" && name != "--tile" && name != "--server" && name != "--parallel" &&
            name != "--retries" && name != "--tiles" && name != "--index" && name != "--timeout" &&
            name != "--token") {
            return in.error("unknown option " + std::string(name));
        }
        auto value = in.value();
        if (!value) return Unexpected{value.error()};
        const std::string_view text = *value;
        if (name == "-o" || name == "--output") {
            if (auto e = once(have_output)) return *e;
            if (text.empty()) return in.error(std::string(name) + " needs a value");
            r.output = std::string(text);
        } else if (name == "--format") {
            if (format) return in.error("--format given twice");
            auto f = parse_format(text);
            if (!f) return in.error(f.error());
            format = *f;
        } else if (name == "--region") {
            if (r.region) return in.error("--region given twice");
            auto region = tessera::parse_region(text);
            if (!region) return in.error("--region " + std::string(text) + ": " + region.error());
            r.region = *region;
            r.region_text = std::string(text);
        } else if (name == "--threads") {
            if (auto e = once(have_threads)) return *e;
            auto n = parse_int(name, text, 0, 4096);
            if (!n) return in.error(n.error());
            r.threads = *n;
        } else if (name == "--server") {
            if (!text.starts_with("http://")) {
                return in.error("--server " + std::string(text) + ": must be an http:// URL");
            }
            r.servers.emplace_back(text);
        } else if (name == "--parallel") {
            if (auto e = once(have_parallel)) return *e;
            auto n = parse_int(name, text, 1, 4096);
            if (!n) return in.error(n.error());
            r.parallel = *n;
        } else if (name == "--retries") {
            if (auto e = once(have_retries)) return *e;
            auto n = parse_int(name, text, 0, 1000);
            if (!n) return in.error(n.error());
            r.retries = *n;
        } else if (name == "--timeout") {
            if (auto e = once(have_timeout)) return *e;
            auto n = parse_int(name, text, 1, 86400);
            if (!n) return in.error(n.error());
            r.timeout_s = *n;
        } else if (name == "--token") {
            if (auto e = once(have_token)) return *e;
            if (auto why = check_token("--token", text)) return in.error(*why);
            r.token = std::string(text);
        } else if (name == "--tiles" || name == "--index") {
            auto& slot = name == "--tiles" ? r.tiles : r.index;
            if (slot) return in.error(std::string(name) + " given twice");
            auto n = parse_int(name, text, name == "--tiles" ? 1 : 0, 1 << 30);
            if (!n) return in.error(n.error());
            slot = *n;
        } else {
            if (auto e = once(have_tile)) return *e;
            if (text != "auto") {
                auto n = parse_int(name, text, 1, 65536);
                if (!n) return in.error(n.error());
                r.tile_size = *n;
            }
        }
    }
    if (r.scene.empty()) return in.error("no scene given");
    if (!have_output) return in.error("no output given (-o OUT, or -o - for standard output)");
    r.format =
        format.value_or(has_extension(r.output, ".pfm") ? ImageFormat::pfm : ImageFormat::png);
    if (r.tiles.has_value() != r.index.has_value()) {
        return in.error("--tiles and --index go together");
    }
    if (r.tiles) {
        if (*r.index >= *r.tiles) {
            return in.error("--index " + std::to_string(*r.index) + ": must be below --tiles " +
                            std::to_string(*r.tiles));
        }
        if (r.region) return in.error("--tiles renders bands of the whole image: no --region");
        if (r.output == "-") return in.error("--tiles writes OUT and OUT.json: no -o -");
        if (r.servers.size() > 1) return in.error("--tiles renders one tile: at most one --server");
    }
    if (r.servers.empty() &&
        (have_parallel || have_retries || have_timeout || have_token || have_mixed)) {
        const char* flag = have_parallel  ? "--parallel"
                           : have_retries ? "--retries"
                           : have_timeout ? "--timeout"
                           : have_token   ? "--token"
                                          : "--allow-mixed-builds";
        return in.error(std::string(flag) + " applies to a render over servers (--server)");
    }
    if (!r.servers.empty() && have_threads) {
        // Taken and dropped, it would look as if it counted: the servers' own --threads do.
        return in.error("--threads applies to a render here; servers use their own --threads");
    }
    // No --tile, or --tile auto: 32 here; over servers, chosen once the scene's cost is known
    // (tiling.h).
    if (r.servers.empty() && r.tile_size == 0) r.tile_size = 32;
    return Command{std::move(r)};
}

Expected<Command, UsageError> parse_stitch(std::span<const std::string_view> args) {
    ArgCursor in(args, "tessera stitch");
    StitchArgs st;
    std::optional<ImageFormat> format;
    bool have_output = false;
    while (in.next()) {
        if (!in.is_option()) {
            if (st.scene.empty()) {
                st.scene = std::string(in.positional());
            } else {
                st.tiles.emplace_back(in.positional());
            }
            continue;
        }
        const std::string_view name = in.name();
        if (name == "-h" || name == "--help") return Command{ShowText{std::string(kStitchHelp)}};
        if (name != "-o" && name != "--output" && name != "--format") {
            return in.error("unknown option " + std::string(name));
        }
        auto value = in.value();
        if (!value) return Unexpected{value.error()};
        if (name == "--format") {
            if (format) return in.error("--format given twice");
            auto f = parse_format(*value);
            if (!f) return in.error(f.error());
            format = *f;
        } else {
            if (have_output) return in.error(std::string(name) + " given twice");
            if (value->empty()) return in.error(std::string(name) + " needs a value");
            have_output = true;
            st.output = std::string(*value);
        }
    }
    if (st.scene.empty()) return in.error("no scene given");
    if (!have_output) return in.error("no output given (-o OUT, or -o - for standard output)");
    if (st.tiles.empty()) return in.error("no tiles given");
    st.format =
        format.value_or(has_extension(st.output, ".pfm") ? ImageFormat::pfm : ImageFormat::png);
    return Command{std::move(st)};
}

Expected<Command, UsageError> parse_validate(std::span<const std::string_view> args) {
    ArgCursor in(args, "tessera validate");
    ValidateArgs v;
    while (in.next()) {
        if (!in.is_option()) {
            if (!v.scene.empty()) {
                return in.error("more than one scene given (" + quoted(v.scene) + " and " +
                                quoted(in.positional()) + ")");
            }
            v.scene = std::string(in.positional());
            continue;
        }
        if (in.name() == "-h" || in.name() == "--help") {
            return Command{ShowText{std::string(kValidateHelp)}};
        }
        return in.error("unknown option " + std::string(in.name()));
    }
    if (v.scene.empty()) return in.error("no scene given");
    return Command{std::move(v)};
}

Expected<Command, UsageError> parse_scene(std::span<const std::string_view> args) {
    ArgCursor in(args, "tessera scene");
    SceneArgs a;
    while (in.next()) {
        if (!in.is_option()) {
            if (!a.model.empty()) {
                return in.error("more than one model given (" + quoted(a.model) + " and " +
                                quoted(in.positional()) + ")");
            }
            a.model = std::string(in.positional());
            continue;
        }
        if (in.name() == "-h" || in.name() == "--help") {
            return Command{ShowText{std::string(kSceneHelp)}};
        }
        return in.error("unknown option " + std::string(in.name()));
    }
    if (a.model.empty()) return in.error("no model given");
    return Command{std::move(a)};
}

}  // namespace

Expected<Command, UsageError> parse_command_line(std::span<const std::string_view> args) {
    auto fail = [](std::string message) {
        return Unexpected{UsageError{"tessera: " + std::move(message), ""}};
    };
    if (args.empty()) return fail("no command given");
    const std::string_view first = args[0];
    const auto rest = args.subspan(1);
    if (first == "-h" || first == "--help" || first == "help") {
        return Command{ShowText{std::string(kProgramHelp)}};
    }
    if (first == "--version") return Command{ShowText{"tessera " + std::string(kVersion) + "\n"}};
    if (first == "render") return parse_render(rest);
    if (first == "validate") return parse_validate(rest);
    if (first == "stitch") return parse_stitch(rest);
    if (first == "scene") return parse_scene(rest);
    if (first.starts_with("-")) return fail("unknown option " + std::string(first));
    return fail("unknown command " + quoted(first));
}

std::optional<std::string> check_token(std::string_view source, std::string_view token) {
    if (token.empty()) return std::string(source) + ": empty";
    if (token.size() > 4096) return std::string(source) + ": longer than 4096 characters";
    for (const char c : token) {
        if (c < 0x21 || c > 0x7e) {
            return std::string(source) + ": only printable ASCII without spaces (RFC 6750)";
        }
    }
    return std::nullopt;
}

bool has_extension(std::string_view path, std::string_view extension) {
    if (path.size() < extension.size()) return false;
    const std::string_view tail = path.substr(path.size() - extension.size());
    return std::equal(tail.begin(), tail.end(), extension.begin(), [](char a, char b) {
        return std::tolower(static_cast<unsigned char>(a)) ==
               std::tolower(static_cast<unsigned char>(b));
    });
}

std::optional<std::string> check_region_fits(const RenderArgs& args, int width, int height) {
    if (!args.region) return std::nullopt;
    if (args.region->fits_inside(width, height)) return std::nullopt;
    return "--region " + args.region_text + ": outside the " + std::to_string(width) + "x" +
           std::to_string(height) + " image";
}

}  // namespace tessera::client
