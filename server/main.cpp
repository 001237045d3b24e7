// tessera-server: the render service (docs/http-api.md, docs/cli.md). Parses the command line,
// loads the example scenes and the tokens, starts the HTTP API, re-reads the tokens on SIGHUP,
// and drains on SIGTERM or SIGINT.
#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "charts.h"
#include "examples.h"
#include "http_api.h"
#include "malloc_policy.h"
#include "options.h"
#include "origin_check.h"
#include "tokens.h"

namespace {

constexpr int kExitFailed = 1;  // could not start: port taken, examples or charts unreadable
constexpr int kExitUsage = 2;

// Blocks SIGINT, SIGTERM and SIGHUP in this thread and in every thread started after it, so that
// they arrive only where sigwait() asks for them, never in the middle of a worker.
sigset_t block_stop_signals() {
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    return signals;
}

// SIGHUP: the token file again. A file that cannot be read or has no token keeps the tokens
// in use (a half-written file must not lock everyone out, nor let everyone in).
void reload_tokens(tessera::server::HttpApi& api, const std::string& path) {
    if (path.empty()) {
        std::fprintf(stderr, "tessera-server: SIGHUP: no --token-file to re-read\n");
        return;
    }
    auto loaded = tessera::server::TokenSet::load(path);
    if (!loaded) {
        std::fprintf(stderr, "tessera-server: SIGHUP: --token-file %s; the tokens in use stay\n",
                     loaded.error().c_str());
        return;
    }
    const std::size_t count = loaded->size();
    api.set_tokens(std::move(loaded).value());
    std::fprintf(stderr, "tessera-server: SIGHUP: %zu token(s) read from %s\n", count,
                 path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    tessera::server::set_malloc_policy();
    using namespace tessera::server;
    const std::vector<std::string_view> args(argv + 1, argv + argc);
    const auto parsed = parse_server_options(args, process_environment());
    if (!parsed) {
        std::fprintf(stderr, "%s\n(see 'tessera-server --help')\n", parsed.error().message.c_str());
        return kExitUsage;
    }
    if (const auto* text = std::get_if<ShowText>(&*parsed)) {
        std::fputs(text->text.c_str(), stdout);
        return 0;
    }
    ServerOptions options = std::get<ServerOptions>(*parsed);

    // Examples: a directory the user named must be readable; the default one may be missing
    // (an installed server without the repository), which only leaves /v1/examples empty.
    Examples examples;
    const bool named = !options.examples_dir.empty();
    const std::string dir = named ? options.examples_dir : default_examples_dir();
    if (!dir.empty()) {
        auto loaded = load_examples(dir);
        if (!loaded && named) {
            std::fprintf(stderr, "tessera-server: --examples-dir %s\n", loaded.error().c_str());
            return kExitFailed;
        }
        if (loaded) examples = std::move(loaded).value();
    }
    if (dir.empty())
        std::fprintf(stderr, "tessera-server: no scenes/ found: /v1/examples is empty\n");
    for (const std::string& skipped : examples.skipped)
        std::fprintf(stderr, "tessera-server: example skipped: %s\n", skipped.c_str());

    // Charts: the same rule; a missing speed-accuracy.json only makes its route answer 404.
    Charts charts;
    const bool charts_named = !options.charts_dir.empty();
    const std::string charts_dir = charts_named ? options.charts_dir : default_charts_dir();
    if (charts_dir.empty()) {
        charts.missing = "no benchmark data yet: no docs/charts/ directory was found";
    } else {
        auto loaded = load_charts(charts_dir);
        if (!loaded && charts_named) {
            std::fprintf(stderr, "tessera-server: --charts-dir %s\n", loaded.error().c_str());
            return kExitFailed;
        }
        if (loaded) charts = std::move(loaded).value();
        if (charts.speed_accuracy.empty()) {
            std::fprintf(stderr, "tessera-server: %s (%s)\n", charts.missing.c_str(),
                         charts_dir.c_str());
        }
    }

    // Tokens: a file that was named but cannot be used is a usage error, before anything runs.
    std::optional<TokenSet> tokens;
    if (!options.token_file.empty()) {
        auto loaded = TokenSet::load(options.token_file);
        if (!loaded) {
            std::fprintf(stderr, "tessera-server: --token-file %s\n(see 'tessera-server --help')\n",
                         loaded.error().c_str());
            return kExitUsage;
        }
        tokens = std::move(loaded).value();
    } else if (!is_loopback_address(options.host)) {
        std::fprintf(stderr,
                     "tessera-server: warning: listening on %s without --token-file: anyone who "
                     "can reach this port can start renders (all of its CPU) and read, cancel "
                     "and watch every job; give --token-file to require a token\n",
                     options.host.c_str());
    }

    const sigset_t stop_signals = block_stop_signals();
    HttpApi api(options, std::move(examples), {}, std::move(charts));
    if (tokens) api.set_tokens(std::move(*tokens));
    const auto port = api.start();
    if (!port) {
        std::fprintf(stderr, "tessera-server: %s\n", port.error().c_str());
        return kExitFailed;
    }
    // The one line on standard output, for people and for scripts that started it on port 0.
    const bool ipv6 = options.host.find(':') != std::string::npos;
    std::printf("tessera-server: listening on http://%s%s%s:%d/\n", ipv6 ? "[" : "",
                options.host.c_str(), ipv6 ? "]" : "", *port);
    std::fflush(stdout);

    int signal_number = 0;
    while (sigwait(&stop_signals, &signal_number) == 0 && signal_number == SIGHUP)
        reload_tokens(api, options.token_file);
    std::fprintf(stderr, "tessera-server: %s: draining (renders in flight get up to %d s)\n",
                 signal_number == SIGINT ? "SIGINT" : "SIGTERM", options.drain_timeout_s);
    // A second signal (Ctrl-C again) cuts the drain short: the renders are cancelled now.
    std::thread([&api, &options, stop_signals] {
        int again = 0;
        while (sigwait(&stop_signals, &again) == 0 && again == SIGHUP)
            reload_tokens(api, options.token_file);
        std::fprintf(stderr, "tessera-server: second signal: cancelling the renders\n");
        api.cancel_renders();
    }).detach();
    api.drain(std::chrono::seconds(options.drain_timeout_s));
    std::fprintf(stderr, "tessera-server: stopped\n");
    return 0;
}
