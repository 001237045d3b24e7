// The command line and environment of tessera-server: defaults, every flag, the TESSERA_*
// fallbacks, a flag beating its variable, and refusals that name the flag.
#include "options.h"

#include <gtest/gtest.h>

#include <map>
#include <thread>
#include <vector>

namespace tessera::server {
namespace {

Environment env_of(std::map<std::string, std::string> vars) {
    return [vars](const std::string& name) -> std::optional<std::string> {
        const auto it = vars.find(name);
        if (it == vars.end()) return std::nullopt;
        return it->second;
    };
}

Expected<ParsedCommandLine, UsageError> parse(std::vector<std::string_view> args,
                                              std::map<std::string, std::string> env = {}) {
    return parse_server_options(args, env_of(std::move(env)));
}

ServerOptions options(std::vector<std::string_view> args,
                      std::map<std::string, std::string> env = {}) {
    const auto parsed = parse(std::move(args), std::move(env));
    EXPECT_TRUE(parsed) << (parsed ? "" : parsed.error().message);
    if (!parsed || !std::holds_alternative<ServerOptions>(*parsed)) return {};
    return std::get<ServerOptions>(*parsed);
}

std::string error(std::vector<std::string_view> args, std::map<std::string, std::string> env = {}) {
    const auto parsed = parse(std::move(args), std::move(env));
    EXPECT_FALSE(parsed);
    return parsed ? "" : parsed.error().message;
}

TEST(ServerOptions, DefaultsAreTheSpecs) {
    const ServerOptions o = options({});
    EXPECT_EQ(o.host, "127.0.0.1");
    EXPECT_EQ(o.port, 8080);
    EXPECT_EQ(o.threads, 0);
    EXPECT_EQ(o.limits.max_body_bytes, 64u << 20);
    EXPECT_EQ(o.limits.max_pixels, 16'000'000);
    EXPECT_EQ(o.limits.max_samples, 4096);
    EXPECT_EQ(o.limits.max_depth, 32);
    EXPECT_EQ(o.limits.max_triangles, 10'000'000u);
    EXPECT_EQ(o.max_concurrent,
              static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    EXPECT_EQ(o.max_queue, 64);
    EXPECT_EQ(o.render_timeout_s, 600);
    EXPECT_EQ(o.request_timeout_s, 60);
    EXPECT_EQ(o.drain_timeout_s, 30);
    EXPECT_EQ(o.max_streams, 16);
    EXPECT_EQ(o.max_jobs, 100);
    EXPECT_EQ(o.job_ttl_s, 600);
    EXPECT_EQ(o.examples_dir, "");
}

TEST(ServerOptions, EveryFlag) {
    const ServerOptions o = options({"--host",      "0.0.0.0",
                                     "--port=9000", "--threads",
                                     "3",           "--max-body-mb",
                                     "2",           "--max-pixels",
                                     "100",         "--max-samples",
                                     "8",           "--max-depth",
                                     "4",           "--max-triangles",
                                     "9",           "--max-concurrent",
                                     "5",           "--max-queue",
                                     "0",           "--max-streams",
                                     "7",           "--render-timeout-s",
                                     "11",          "--drain-timeout-s",
                                     "0",           "--max-jobs",
                                     "12",          "--job-ttl-s",
                                     "13",          "--examples-dir",
                                     "/x",          "--request-timeout-s",
                                     "14"});
    EXPECT_EQ(o.host, "0.0.0.0");
    EXPECT_EQ(o.port, 9000);
    EXPECT_EQ(o.threads, 3);
    EXPECT_EQ(o.limits.max_body_bytes, 2u << 20);
    EXPECT_EQ(o.limits.max_pixels, 100);
    EXPECT_EQ(o.limits.max_samples, 8);
    EXPECT_EQ(o.limits.max_depth, 4);
    EXPECT_EQ(o.limits.max_triangles, 9u);
    EXPECT_EQ(o.max_concurrent, 5);
    EXPECT_EQ(o.max_queue, 0);
    EXPECT_EQ(o.max_streams, 7);
    EXPECT_EQ(o.render_timeout_s, 11);
    EXPECT_EQ(o.drain_timeout_s, 0);
    EXPECT_EQ(o.max_jobs, 12);
    EXPECT_EQ(o.job_ttl_s, 13);
    EXPECT_EQ(o.examples_dir, "/x");
    EXPECT_EQ(o.request_timeout_s, 14);
}

TEST(ServerOptions, EnvironmentFallbacksAndTheFlagWins) {
    const std::map<std::string, std::string> env = {{"TESSERA_PORT", "9100"},
                                                    {"TESSERA_MAX_BODY_MB", "3"},
                                                    {"TESSERA_HOST", "::1"},
                                                    {"TESSERA_EXAMPLES_DIR", "/scenes"},
                                                    {"TESSERA_RENDER_TIMEOUT_S", "7"}};
    ServerOptions o = options({}, env);
    EXPECT_EQ(o.port, 9100);
    EXPECT_EQ(o.limits.max_body_bytes, 3u << 20);
    EXPECT_EQ(o.host, "::1");
    EXPECT_EQ(o.examples_dir, "/scenes");
    EXPECT_EQ(o.render_timeout_s, 7);
    o = options({"--port", "9200"}, env);
    EXPECT_EQ(o.port, 9200);
    EXPECT_EQ(o.limits.max_body_bytes, 3u << 20);
}

TEST(ServerOptions, ChartsDirectoryByFlagOrEnvironment) {
    EXPECT_EQ(options({}).charts_dir, "");
    EXPECT_EQ(options({"--charts-dir", "/c"}).charts_dir, "/c");
    EXPECT_EQ(options({}, {{"TESSERA_CHARTS_DIR", "/d"}}).charts_dir, "/d");
    EXPECT_EQ(options({"--charts-dir=/c"}, {{"TESSERA_CHARTS_DIR", "/d"}}).charts_dir, "/c");
    EXPECT_EQ(error({"--charts-dir="}), "tessera-server: --charts-dir=: must not be empty");
}

TEST(ServerOptions, RefusalsNameTheFlag) {
    EXPECT_EQ(error({"--port", "abc"}), "tessera-server: --port abc: not an integer");
    EXPECT_EQ(error({"--port", "70000"}),
              "tessera-server: --port 70000: must be between 0 and 65535");
    EXPECT_EQ(error({"--max-concurrent", "0"}),
              "tessera-server: --max-concurrent 0: must be between 1 and 4096");
    EXPECT_EQ(error({"--max-queue", "-1"}),
              "tessera-server: --max-queue -1: must be between 0 and 4096");
    EXPECT_EQ(error({"--threads"}), "tessera-server: --threads needs a value");
    EXPECT_EQ(error({"--port", "1", "--port", "2"}), "tessera-server: --port given twice");
    EXPECT_EQ(error({"--bogus", "1"}), "tessera-server: unknown option --bogus");
    EXPECT_EQ(error({"serve"}),
              "tessera-server: unexpected argument 'serve' (it takes only options)");
    EXPECT_EQ(error({"--host="}), "tessera-server: --host=: must not be empty");
    EXPECT_EQ(error({}, {{"TESSERA_PORT", "x"}}),
              "tessera-server: TESSERA_PORT=x (for --port): not an integer");
    // A bad variable is refused even when the flag would override it: it is still a mistake.
    EXPECT_FALSE(parse({"--port", "1"}, {{"TESSERA_PORT", "x"}}));
}

TEST(ServerOptions, HelpAndVersion) {
    for (std::string_view flag : {"--help", "-h"}) {
        const auto parsed = parse({flag});
        ASSERT_TRUE(parsed);
        const auto& text = std::get<ShowText>(*parsed).text;
        for (const char* mention :
             {"--max-body-mb", "TESSERA_MAX_BODY_MB", "--drain-timeout-s", "--examples-dir",
              "--charts-dir", "TESSERA_CHARTS_DIR", "Exit status"}) {
            EXPECT_NE(text.find(mention), std::string::npos) << mention;
        }
    }
    const auto version = parse({"--version"});
    ASSERT_TRUE(version);
    EXPECT_EQ(std::get<ShowText>(*version).text, "tessera-server 0.1.0\n");
}

}  // namespace
}  // namespace tessera::server

namespace tessera::server {
namespace {

TEST(ServerOptions, TokensHostsAndRaysFlags) {
    const ServerOptions none = options({});
    EXPECT_TRUE(none.token_file.empty());
    EXPECT_FALSE(none.metrics_public);
    EXPECT_TRUE(none.allowed_hosts.empty());
    EXPECT_EQ(none.limits.max_rays, kDefaultMaxRays);

    const ServerOptions o =
        options({"--token-file", "/run/secrets/tokens", "--metrics-public", "--allowed-host",
                 "a.test", "--allowed-host=b.test", "--max-rays", "2.5e9"});
    EXPECT_EQ(o.token_file, "/run/secrets/tokens");
    EXPECT_TRUE(o.metrics_public);
    EXPECT_EQ(o.allowed_hosts, (std::vector<std::string>{"a.test", "b.test"}));
    EXPECT_EQ(o.limits.max_rays, 2.5e9);
    EXPECT_EQ(options({"--max-rays", "1000"}).limits.max_rays, 1000.0);

    const ServerOptions e = options({}, {{"TESSERA_TOKEN_FILE", "/t"},
                                         {"TESSERA_METRICS_PUBLIC", "1"},
                                         {"TESSERA_ALLOWED_HOSTS", "a.test, b.test,"},
                                         {"TESSERA_MAX_RAYS", "1e6"}});
    EXPECT_EQ(e.token_file, "/t");
    EXPECT_TRUE(e.metrics_public);
    EXPECT_EQ(e.allowed_hosts, (std::vector<std::string>{"a.test", "b.test"}));
    EXPECT_EQ(e.limits.max_rays, 1e6);
    // The flags replace the variable's list.
    EXPECT_EQ(
        options({"--allowed-host", "c.test"}, {{"TESSERA_ALLOWED_HOSTS", "a.test"}}).allowed_hosts,
        (std::vector<std::string>{"c.test"}));
    EXPECT_FALSE(options({}, {{"TESSERA_METRICS_PUBLIC", "0"}}).metrics_public);

    EXPECT_NE(error({"--max-rays", "0"}).find("--max-rays 0: must be between"), std::string::npos);
    EXPECT_NE(error({"--max-rays", "lots"}).find("not a number"), std::string::npos);
    EXPECT_NE(error({"--token-file", ""}).find("--token-file"), std::string::npos);
    EXPECT_NE(error({}, {{"TESSERA_METRICS_PUBLIC", "maybe"}}).find("TESSERA_METRICS_PUBLIC"),
              std::string::npos);
    EXPECT_NE(error({"--token-file", "a", "--token-file", "b"}).find("given twice"),
              std::string::npos);
}

TEST(ServerOptions, SceneCacheBudgetByFlagOrEnvironment) {
    EXPECT_EQ(options({}).scene_cache_bytes, std::uint64_t{1024} << 20);
    EXPECT_EQ(options({"--scene-cache-mb", "3"}).scene_cache_bytes, std::uint64_t{3} << 20);
    EXPECT_EQ(options({"--scene-cache-mb", "0"}).scene_cache_bytes, 0u);
    EXPECT_EQ(options({}, {{"TESSERA_SCENE_CACHE_MB", "7"}}).scene_cache_bytes,
              std::uint64_t{7} << 20);
    EXPECT_EQ(options({"--scene-cache-mb=2"}, {{"TESSERA_SCENE_CACHE_MB", "7"}}).scene_cache_bytes,
              std::uint64_t{2} << 20);
    EXPECT_NE(error({"--scene-cache-mb", "-1"}).find("--scene-cache-mb -1"), std::string::npos);
}

}  // namespace
}  // namespace tessera::server
