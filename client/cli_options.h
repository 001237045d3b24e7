// The command line of `tessera` (docs/cli.md): each subcommand's arguments, parsed and
// checked into plain values before any work starts.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tessera/expected.h"
#include "tessera/image_io.h"
#include "tessera/region.h"

namespace tessera::client {

// `--help` or `--version`: the text to print on standard output, then exit 0.
struct ShowText {
    std::string text;
};

struct RenderArgs {
    std::string scene;                      // a path, or "-" for standard input
    std::string output;                     // a path, or "-" for standard output
    ImageFormat format = ImageFormat::png;  // --format, else from the output's extension
    std::optional<Region> region;           // checked against the image once it is known
    std::string region_text;                // --region as given, for that check's message
    int threads = 0;                        // 0: one per hardware thread
    int tile_size = 0;                      // --tile; 0 (auto): 32 here, chosen over servers
    bool stats = false;
    bool quiet = false;                // --quiet: no progress bar, even on a terminal
    bool spd = false;                  // render under the SPD test procedure (spd_procedure)
    std::vector<std::string> servers;  // --server URL, repeatable: render over them
    int parallel = 0;                  // requests in flight in all; 0: two per server
    int retries = 3;
    int timeout_s = 600;              // --timeout: the whole of one tile's request
    std::string token;                // --token (main falls back to TESSERA_TOKEN); never printed
    bool allow_mixed_builds = false;  // --allow-mixed-builds
    std::optional<int> tiles, index;  // --tiles N --index I: tile I of N alone, for batches
};

struct StitchArgs {
    std::string scene;
    std::string output;
    ImageFormat format = ImageFormat::png;  // from the output's extension or --format
    std::vector<std::string> tiles;
};

struct ValidateArgs {
    std::string scene;  // a path, or "-" for standard input
};

// `tessera scene MODEL`: the scene that frames a model, on standard output.
struct SceneArgs {
    std::string model;  // a path to an OBJ, PLY, ... file
};

using Command = std::variant<ShowText, RenderArgs, ValidateArgs, StitchArgs, SceneArgs>;

struct UsageError {
    std::string message;     // the whole line, program and subcommand first
    std::string subcommand;  // whose --help to point at; empty for the program's
};

// Parses the arguments after the program name.
Expected<Command, UsageError> parse_command_line(std::span<const std::string_view> args);

// Why `token` cannot be a bearer token (RFC 6750's characters: printable ASCII, no spaces),
// naming `source` but never the token itself; nothing when it can.
std::optional<std::string> check_token(std::string_view source, std::string_view token);

// Whether `path` ends in `extension` (".pfm"), ignoring case.
bool has_extension(std::string_view path, std::string_view extension);

// "--region 0,0,800,10: outside the 640x480 image", or nothing when the region fits.
std::optional<std::string> check_region_fits(const RenderArgs& args, int width, int height);

}  // namespace tessera::client
