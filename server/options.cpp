#include "options.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <set>
#include <thread>
#include <vector>

namespace tessera::server {

namespace {

// Kept in step with project(VERSION) in the top-level CMakeLists.txt.
constexpr std::string_view kVersion = "0.1.0";

int core_count() {
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// One flag: its name, the range of its value, where the value goes, and its line of help.
// Integer flags have low <= high; text flags have low > high.
struct Flag {
    std::string_view name;
    std::string_view placeholder;
    std::string_view help;
    std::int64_t low = 0;
    std::int64_t high = -1;
    void (*set_int)(ServerOptions&, std::int64_t) = nullptr;
    void (*set_text)(ServerOptions&, std::string) = nullptr;
    // A switch takes no value on the command line (its variable: 1/true/yes or 0/false/no).
    void (*set_switch)(ServerOptions&, bool) = nullptr;
    // A number that may be written 1e11; low and high bound it too.
    void (*set_number)(ServerOptions&, double) = nullptr;
    bool repeatable = false;  // each use adds a value; its variable holds a comma-separated list
    std::string_view env;     // the variable's name when it is not the flag's (env_name)
    bool is_text() const { return set_text != nullptr; }
};

// The order is the order of --help.
const std::vector<Flag>& flags() {
    static const std::vector<Flag> table = {
        {"--host", "ADDR", "address to listen on (default 127.0.0.1: this machine only)", 0, -1,
         nullptr, [](ServerOptions& o, std::string v) { o.host = std::move(v); }},
        {"--port", "N", "TCP port, 0 for any free one (default 8080)", 0, 65535,
         [](ServerOptions& o, std::int64_t v) { o.port = static_cast<int>(v); }},
        {"--threads", "N", "tracing threads per render, 0: one per core (default 0)", 0, 4096,
         [](ServerOptions& o, std::int64_t v) { o.threads = static_cast<int>(v); }},
        {"--max-body-mb", "N", "largest request body, MiB (default 64)", 1, 1 << 20,
         [](ServerOptions& o, std::int64_t v) {
             o.limits.max_body_bytes = static_cast<std::uint64_t>(v) << 20;
         }},
        {"--max-pixels", "N", "most pixels one render may have (default 16000000)", 1,
         std::int64_t{1} << 40, [](ServerOptions& o, std::int64_t v) { o.limits.max_pixels = v; }},
        {"--max-samples", "N",
         "most camera samples per pixel, and shadow rays per area light (default 4096)", 1, 1 << 30,
         [](ServerOptions& o, std::int64_t v) { o.limits.max_samples = static_cast<int>(v); }},
        {"--max-depth", "N", "largest render.max_depth (default 32)", 0, 1000,
         [](ServerOptions& o, std::int64_t v) { o.limits.max_depth = static_cast<int>(v); }},
        {"--max-triangles", "N", "most triangles per scene (default 10000000)", 0,
         std::int64_t{1} << 40,
         [](ServerOptions& o, std::int64_t v) {
             o.limits.max_triangles = static_cast<std::uint64_t>(v);
         }},
        {"--max-concurrent", "N", "renders traced at once (default: the number of cores)", 1, 4096,
         [](ServerOptions& o, std::int64_t v) { o.max_concurrent = static_cast<int>(v); }},
        {"--max-queue", "N", "renders waiting for a free slot; more get 503 (default 64)", 0, 4096,
         [](ServerOptions& o, std::int64_t v) { o.max_queue = static_cast<int>(v); }},
        {"--max-streams", "N", "event streams open at once; more get 503 (default 16)", 1, 4096,
         [](ServerOptions& o, std::int64_t v) { o.max_streams = static_cast<int>(v); }},
        {"--render-timeout-s", "S", "longest a render may trace, seconds (default 600)", 1,
         1'000'000,
         [](ServerOptions& o, std::int64_t v) { o.render_timeout_s = static_cast<int>(v); }},
        {"--request-timeout-s", "S",
         "longest a request's headers and body may take to arrive, seconds (default 60)", 1,
         1'000'000,
         [](ServerOptions& o, std::int64_t v) { o.request_timeout_s = static_cast<int>(v); }},
        {"--drain-timeout-s", "S",
         "on SIGTERM/SIGINT, how long renders in flight may take to finish (default 30)", 0,
         1'000'000,
         [](ServerOptions& o, std::int64_t v) { o.drain_timeout_s = static_cast<int>(v); }},
        {"--max-jobs", "N", "finished jobs kept for GET; the oldest go first (default 100)", 0,
         1'000'000, [](ServerOptions& o, std::int64_t v) { o.max_jobs = static_cast<int>(v); }},
        {"--job-ttl-s", "S", "how long a finished job is kept, seconds (default 600)", 0,
         100'000'000, [](ServerOptions& o, std::int64_t v) { o.job_ttl_s = static_cast<int>(v); }},
        {"--scene-cache-mb", "N",
         "memory for scenes kept built (PUT /v1/scenes/ID), MiB; the least recently used go "
         "first, 0 keeps none (default 1024)",
         0, 1 << 30,
         [](ServerOptions& o, std::int64_t v) {
             o.scene_cache_bytes = static_cast<std::uint64_t>(v) << 20;
         }},
        {"--examples-dir", "DIR",
         "the scenes served by /v1/examples (default: the repository's scenes/)", 0, -1, nullptr,
         [](ServerOptions& o, std::string v) { o.examples_dir = std::move(v); }},
        {"--charts-dir", "DIR",
         "the speed-accuracy.json served by /v1/charts/speed-accuracy (default: the "
         "repository's docs/charts/)",
         0, -1, nullptr, [](ServerOptions& o, std::string v) { o.charts_dir = std::move(v); }},
        {.name = "--max-rays",
         .placeholder = "N",
         .help = "most rays a render may spawn at worst (every branch to max_depth), 1e11 or "
                 "100000000000 (default 1e11)",
         .low = 1,
         .high = std::int64_t{1} << 62,
         .set_number = [](ServerOptions& o, double v) { o.limits.max_rays = v; }},
        {.name = "--token-file",
         .placeholder = "PATH",
         .help = "bearer tokens, one a line (# comments): every route but /healthz, /readyz and "
                 "the page's files then needs one; SIGHUP re-reads it (default: none)",
         .set_text = [](ServerOptions& o, std::string v) { o.token_file = std::move(v); }},
        {.name = "--metrics-public",
         .help = "with --token-file: /metrics needs no token",
         .set_switch = [](ServerOptions& o, bool v) { o.metrics_public = v; }},
        {.name = "--allowed-host",
         .placeholder = "NAME",
         .help = "on a loopback address: a Host name to answer besides localhost, 127.x.x.x and "
                 "[::1] (repeatable; the variable is comma-separated)",
         .set_text = [](ServerOptions& o,
                        std::string v) { o.allowed_hosts.push_back(std::move(v)); },
         .repeatable = true,
         .env = "TESSERA_ALLOWED_HOSTS"},
    };
    return table;
}

// "--max-body-mb" -> "TESSERA_MAX_BODY_MB".
std::string env_name(const Flag& f) {
    if (!f.env.empty()) return std::string(f.env);
    const std::string_view flag = f.name;
    std::string name = "TESSERA_";
    for (char c : flag.substr(2))
        name += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return name;
}

std::string help_text() {
    std::string text =
        "tessera-server: the Tessera render service, HTTP API v1 (docs/http-api.md).\n"
        "\n"
        "Usage: tessera-server [options]\n"
        "\n"
        "Options (each also read from the environment variable after it; a flag wins):\n";
    for (const Flag& f : flags()) {
        std::string left = "  ";
        left += f.name;
        if (!f.placeholder.empty()) {
            left += ' ';
            left += f.placeholder;
        }
        left.resize(std::max<std::size_t>(left.size() + 1, 26), ' ');
        text += left + std::string(f.help) + "\n";
        text += std::string(26, ' ') + "[" + env_name(f) + "]\n";
    }
    text +=
        "  -h, --help              print this help\n"
        "  --version               print the version\n"
        "\n"
        "It prints the URL it listens on to standard output and one line per request to\n"
        "standard error. SIGTERM or SIGINT drains: new work gets 503, renders in flight\n"
        "finish (up to --drain-timeout-s), then it exits 0. SIGHUP re-reads --token-file.\n"
        "Exit status: 0 after a drain (also --help, --version), 1 when it cannot start (the\n"
        "port is taken, the examples or charts cannot be read), 2 on bad usage (a\n"
        "--token-file that cannot be read or has no token included).\n";
    return text;
}

const Flag* find_flag(std::string_view name) {
    for (const Flag& f : flags()) {
        if (f.name == name) return &f;
    }
    return nullptr;
}

// Sets the flag's value from `text`; the error says why not, after `source` (what the user
// wrote: "--port abc" or "TESSERA_PORT=abc (for --port)").
std::optional<std::string> apply(const Flag& flag, std::string_view text, const std::string& source,
                                 ServerOptions& options) {
    if (flag.set_switch) {
        if (text == "1" || text == "true" || text == "yes") {
            flag.set_switch(options, true);
        } else if (text == "0" || text == "false" || text == "no" || text.empty()) {
            flag.set_switch(options, false);
        } else {
            return source + ": must be 1, true, yes, 0, false or no";
        }
        return std::nullopt;
    }
    if (flag.set_number) {
        double value = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
            return source + ": not a number";
        }
        if (!(value >= static_cast<double>(flag.low) && value <= static_cast<double>(flag.high))) {
            return source + ": must be between " + std::to_string(flag.low) + " and " +
                   std::to_string(flag.high);
        }
        flag.set_number(options, value);
        return std::nullopt;
    }
    if (flag.is_text()) {
        if (text.empty()) return source + ": must not be empty";
        flag.set_text(options, std::string(text));
        return std::nullopt;
    }
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    const std::string range =
        ": must be between " + std::to_string(flag.low) + " and " + std::to_string(flag.high);
    if (ec == std::errc::result_out_of_range) return source + range;
    if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
        return source + ": not an integer";
    }
    if (value < flag.low || value > flag.high) return source + range;
    flag.set_int(options, value);
    return std::nullopt;
}

Unexpected<UsageError> usage(const std::string& message) {
    return Unexpected{UsageError{"tessera-server: " + message}};
}

}  // namespace

Environment process_environment() {
    return [](const std::string& name) -> std::optional<std::string> {
        if (const char* value = std::getenv(name.c_str())) return std::string(value);
        return std::nullopt;
    };
}

Expected<ParsedCommandLine, UsageError> parse_server_options(std::span<const std::string_view> args,
                                                             const Environment& env) {
    ServerOptions options;
    options.max_concurrent = core_count();

    // The environment first, so that a flag overrides it.
    for (const Flag& f : flags()) {
        const std::string name = env_name(f);
        const std::optional<std::string> value = env ? env(name) : std::nullopt;
        if (!value) continue;
        const std::string source = name + "=" + *value + " (for " + std::string(f.name) + ")";
        if (f.repeatable) {
            std::string_view list = *value;
            while (!list.empty()) {
                const std::size_t comma = std::min(list.find(','), list.size());
                std::string_view item = list.substr(0, comma);
                while (!item.empty() && item.front() == ' ')
                    item.remove_prefix(1);
                while (!item.empty() && item.back() == ' ')
                    item.remove_suffix(1);
                if (!item.empty()) {
                    if (auto error = apply(f, item, source, options)) return usage(*error);
                }
                list.remove_prefix(std::min(comma + 1, list.size()));
            }
            continue;
        }
        if (auto error = apply(f, *value, source, options)) return usage(*error);
    }
    // A repeated flag replaces its variable's list rather than adding to it.
    bool flag_hosts = false;

    std::set<std::string_view> seen;
    for (std::size_t i = 0; i < args.size(); ++i) {
        std::string_view arg = args[i];
        if (arg == "-h" || arg == "--help") return ParsedCommandLine{ShowText{help_text()}};
        if (arg == "--version") {
            return ParsedCommandLine{ShowText{"tessera-server " + std::string(kVersion) + "\n"}};
        }
        std::optional<std::string_view> inline_value;
        if (arg.starts_with("--")) {
            if (const std::size_t eq = arg.find('='); eq != std::string_view::npos) {
                inline_value = arg.substr(eq + 1);
                arg = arg.substr(0, eq);
            }
        }
        const Flag* flag = find_flag(arg);
        if (!flag) {
            if (arg.starts_with("-")) return usage("unknown option " + std::string(arg));
            return usage("unexpected argument '" + std::string(arg) + "' (it takes only options)");
        }
        if (!seen.insert(flag->name).second && !flag->repeatable) {
            return usage(std::string(arg) + " given twice");
        }
        if (flag->repeatable && !flag_hosts) {
            options.allowed_hosts.clear();
            flag_hosts = true;
        }
        std::string_view value;
        if (flag->set_switch && !inline_value) {
            value = "1";
        } else if (inline_value) {
            value = *inline_value;
        } else if (i + 1 < args.size()) {
            value = args[++i];
        } else {
            return usage(std::string(arg) + " needs a value");
        }
        // The message quotes the flag as it was written.
        const std::string source =
            std::string(arg) + (inline_value ? "=" : " ") + std::string(value);
        if (auto error = apply(*flag, value, source, options)) return usage(*error);
    }
    return ParsedCommandLine{std::move(options)};
}

}  // namespace tessera::server
