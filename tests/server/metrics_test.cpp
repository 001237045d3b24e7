// /metrics is Prometheus text (exposition format 0.0.4), read back by a small parser of that
// format: every sample belongs to a family with # HELP and # TYPE, counters end in _total, the
// histogram has cumulative _bucket{le=...} up to +Inf equal to _count, and _sum.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "metrics.h"
#include "test_server.h"

namespace tessera::server::test {
namespace {

struct Sample {
    std::string name;
    std::map<std::string, std::string> labels;
    double value = 0;
};

struct Exposition {
    std::map<std::string, std::string> types;  // family -> counter | gauge | histogram
    std::map<std::string, std::string> help;
    std::vector<Sample> samples;
};

// Parses the text format; fails the test at the first line that is not of it.
Exposition parse_prometheus(const std::string& text) {
    Exposition e;
    static const std::regex comment(R"(# (HELP|TYPE) ([a-zA-Z_:][a-zA-Z0-9_:]*) (.+))");
    // Label values are quoted and may hold any character, braces included ("/v1/jobs/{id}").
    static const std::regex sample(
        R"re(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{((?:[^"}]|"(?:[^"\\]|\\.)*")*)\})? ([-+]?([0-9.eE+-]+|Inf|NaN)))re");
    static const std::regex label(R"re(([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)",?)re");
    EXPECT_TRUE(text.empty() || text.back() == '\n');
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_match(line, m, comment)) {
            (m[1] == "TYPE" ? e.types : e.help)[m[2]] = m[3];
            continue;
        }
        if (!std::regex_match(line, m, sample)) {
            ADD_FAILURE() << "not Prometheus text: '" << line << "'";
            continue;
        }
        Sample s;
        s.name = m[1];
        s.value = std::stod(m[4]);
        const std::string labels = m[3];
        for (std::sregex_iterator it(labels.begin(), labels.end(), label), end; it != end; ++it)
            s.labels[(*it)[1]] = (*it)[2];
        e.samples.push_back(std::move(s));
    }
    return e;
}

// The family a sample belongs to: its name less a histogram suffix.
std::string family_of(const Exposition& e, const std::string& name) {
    for (const char* suffix : {"_bucket", "_sum", "_count"}) {
        const std::string s = suffix;
        if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
            const std::string base = name.substr(0, name.size() - s.size());
            if (e.types.count(base) && e.types.at(base) == "histogram") return base;
        }
    }
    return name;
}

void expect_well_formed(const Exposition& e) {
    for (const Sample& s : e.samples) {
        const std::string family = family_of(e, s.name);
        ASSERT_TRUE(e.types.count(family)) << s.name << " has no # TYPE";
        EXPECT_TRUE(e.help.count(family)) << s.name << " has no # HELP";
        if (e.types.at(family) == "counter") {
            EXPECT_TRUE(s.name.ends_with("_total")) << s.name;
            EXPECT_GE(s.value, 0) << s.name;
        }
    }
    for (const auto& [family, type] : e.types) {
        if (type != "histogram") continue;
        double previous = 0, inf = -1, count = -1;
        bool sum = false;
        for (const Sample& s : e.samples) {
            if (s.name == family + "_bucket") {
                ASSERT_TRUE(s.labels.count("le")) << family;
                EXPECT_GE(s.value, previous) << family << " buckets must be cumulative";
                previous = s.value;
                if (s.labels.at("le") == "+Inf") inf = s.value;
            }
            if (s.name == family + "_count") count = s.value;
            if (s.name == family + "_sum") sum = true;
        }
        EXPECT_EQ(inf, count) << family << ": the +Inf bucket is the count";
        EXPECT_TRUE(sum) << family;
    }
}

double value_of(const Exposition& e, const std::string& name,
                const std::map<std::string, std::string>& labels = {}) {
    for (const Sample& s : e.samples)
        if (s.name == name && s.labels == labels) return s.value;
    return -1;
}

TEST(Metrics, TheTextOfNewCountersParses) {
    Metrics m;
    const Exposition e = parse_prometheus(m.text({}));
    expect_well_formed(e);
    EXPECT_EQ(e.types.at("tessera_render_seconds"), "histogram");
    EXPECT_EQ(value_of(e, "tessera_render_seconds_count"), 0);
}

TEST(Metrics, CountsAndBuckets) {
    Metrics m;
    m.count_request("/v1/render", 200);
    m.count_request("/v1/render", 200);
    m.count_request("/v1/jobs/{id}", 404);
    m.count_render("done", 0.02, 100);
    m.count_render("done", 3.0, 50);
    m.count_render("cancelled", 9.0, 7);
    const Exposition e = parse_prometheus(m.text({2, 1, 3, 4, 11}));
    expect_well_formed(e);
    EXPECT_EQ(
        value_of(e, "tessera_http_requests_total", {{"route", "/v1/render"}, {"status", "200"}}),
        2);
    EXPECT_EQ(
        value_of(e, "tessera_http_requests_total", {{"route", "/v1/jobs/{id}"}, {"status", "404"}}),
        1);
    EXPECT_EQ(value_of(e, "tessera_render_seconds_bucket", {{"le", "0.025"}}), 1);
    EXPECT_EQ(value_of(e, "tessera_render_seconds_bucket", {{"le", "5"}}), 2);
    EXPECT_EQ(value_of(e, "tessera_render_seconds_count"), 2);
    EXPECT_DOUBLE_EQ(value_of(e, "tessera_render_seconds_sum"), 3.02);
    EXPECT_EQ(value_of(e, "tessera_rays_total"), 157);
    EXPECT_EQ(value_of(e, "tessera_renders_total", {{"outcome", "cancelled"}}), 1);
    EXPECT_EQ(value_of(e, "tessera_render_queue_length"), 2);
    EXPECT_EQ(value_of(e, "tessera_renders_in_flight"), 1);
    EXPECT_EQ(value_of(e, "tessera_event_streams"), 3);
    EXPECT_EQ(value_of(e, "tessera_jobs_kept"), 4);
    EXPECT_EQ(value_of(e, "tessera_renders_accepted_total"), 11);
}

TEST(Metrics, ServedAsPrometheusTextAndCountingWhatHappened) {
    TestServer server;
    auto c = server.client();
    c.Post("/v1/render", sphere_scene(8, 8), "application/json");
    c.Post("/v1/render", "{", "application/json");
    c.Get("/nope");
    auto res = c.Get("/metrics");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
    const Exposition e = parse_prometheus(res->body);
    expect_well_formed(e);
    EXPECT_EQ(
        value_of(e, "tessera_http_requests_total", {{"route", "/v1/render"}, {"status", "200"}}),
        1);
    EXPECT_EQ(
        value_of(e, "tessera_http_requests_total", {{"route", "/v1/render"}, {"status", "400"}}),
        1);
    EXPECT_EQ(
        value_of(e, "tessera_http_requests_total", {{"route", "unmatched"}, {"status", "404"}}), 1);
    EXPECT_EQ(value_of(e, "tessera_render_seconds_count"), 1);
    EXPECT_GE(value_of(e, "tessera_rays_total"), 64);
    EXPECT_EQ(value_of(e, "tessera_renders_in_flight"), 0);
    EXPECT_EQ(value_of(e, "tessera_render_queue_length"), 0);
}

}  // namespace
}  // namespace tessera::server::test
