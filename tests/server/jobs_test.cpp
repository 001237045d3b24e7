// Jobs through the HTTP API: states and progress, the image so far, events (order,
// completeness, late subscribers, resuming), cancel, the time limit, bounded retention and
// bounded event streams.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "jobs.h"
#include "tessera/image_io.h"
#include "test_server.h"

namespace tessera::server::test {
namespace {

using nlohmann::json;

// Every pixel of the region is covered by exactly one tile event.
void expect_tiles_cover_exactly_once(const std::vector<Event>& events, const Region& region) {
    std::vector<int> covered(static_cast<std::size_t>(region.width) * region.height, 0);
    for (const Event& e : events) {
        if (e.name != "tile") continue;
        const int x = e.data["x"], y = e.data["y"], w = e.data["w"], h = e.data["h"];
        ASSERT_GE(x, region.x);
        ASSERT_GE(y, region.y);
        ASSERT_LE(x + w, region.x + region.width);
        ASSERT_LE(y + h, region.y + region.height);
        for (int j = y; j < y + h; ++j)
            for (int i = x; i < x + w; ++i)
                ++covered[static_cast<std::size_t>(j - region.y) * region.width + (i - region.x)];
    }
    for (std::size_t i = 0; i < covered.size(); ++i)
        ASSERT_EQ(covered[i], 1) << "pixel " << i;
}

TEST(Jobs, AJobIsAcceptedRunsAndEndsDoneWithItsImage) {
    TestServer server;
    const std::string scene = sphere_scene(70, 40, 2);
    auto res = server.client().Post("/v1/jobs", scene, "application/json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 202);
    const json accepted = json::parse(res->body);
    const std::string id = accepted["id"];
    EXPECT_EQ(accepted["status"], "/v1/jobs/" + id);
    EXPECT_EQ(res->get_header_value("Location"), "/v1/jobs/" + id);
    EXPECT_EQ(id.size(), 32u);

    const json status = wait_job(server, id);
    EXPECT_EQ(status["state"], "done");
    EXPECT_EQ(status["progress"], 1.0);
    EXPECT_EQ(status["tiles_total"], 3 * 2);
    EXPECT_EQ(status["tiles_done"], 3 * 2);
    EXPECT_GE(status["elapsed_ms"].get<double>(), 0);
    EXPECT_FALSE(status.contains("error"));

    auto image = server.client().Get(("/v1/jobs/" + id + "/image").c_str());
    ASSERT_TRUE(image);
    EXPECT_EQ(image->status, 200);
    EXPECT_EQ(image->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(image->get_header_value("Cache-Control"), "no-store");
    EXPECT_EQ(image->get_header_value("X-Job-State"), "done");
    EXPECT_TRUE(image->has_header("X-Render-Ms"));
    // The job's image is the same bytes as the answer of /v1/render.
    auto direct = server.client().Post("/v1/render", scene, "application/json");
    ASSERT_TRUE(direct);
    EXPECT_EQ(image->body, direct->body);
}

// The image of a job not yet ended is one snapshot shared by every request (here a queued
// job's, which never changes), and a job cancelled in the queue keeps it as its final image.
TEST(Jobs, AnUnfinishedJobsImageIsEncodedOnceAndShared) {
    Metrics metrics;
    RenderRequest request;
    request.region = {0, 0, 64, 48};
    const auto job = std::make_shared<Job>("q", request, /*keep_progress=*/true, metrics);
    const JobImage first = job->image();
    ASSERT_TRUE(first.bytes);
    EXPECT_EQ(first.status.state, JobState::queued);
    EXPECT_EQ(job->image().bytes, first.bytes);  // the same bytes, not an encode of their own
    EXPECT_TRUE(job->stop(StopReason::user));
    const JobImage cancelled = job->image();
    EXPECT_EQ(cancelled.status.state, JobState::cancelled);
    EXPECT_EQ(cancelled.bytes, first.bytes);

    // Cancelled before anyone asked: encoded once, on the first request, then stored.
    const auto other = std::make_shared<Job>("c", request, /*keep_progress=*/true, metrics);
    EXPECT_TRUE(other->stop(StopReason::user));
    const JobImage once = other->image();
    ASSERT_TRUE(once.bytes);
    EXPECT_EQ(other->image().bytes, once.bytes);
    EXPECT_EQ(*once.bytes, *first.bytes);
}

TEST(Jobs, StatusWhileRunningShowsProgress) {
    TestServer server;
    const std::string id = submit_job(server, long_scene());
    json status;
    ASSERT_TRUE(eventually([&] {
        auto res = server.client().Get(("/v1/jobs/" + id).c_str());
        status = json::parse(res->body);
        return status["state"] == "running" && status["tiles_done"].get<int>() >= 1;
    }));
    EXPECT_EQ(status["tiles_total"], 64);
    EXPECT_GT(status["progress"].get<double>(), 0);
    EXPECT_LT(status["progress"].get<double>(), 1);
    EXPECT_EQ(server.client().Delete(("/v1/jobs/" + id).c_str())->status, 200);
}

TEST(Jobs, TheImageSoFarHasFinishedTilesOnBlack) {
    TestServer server;
    const std::string id = submit_job(server, long_scene(), "?format=pfm");
    ASSERT_TRUE(eventually([&] {
        auto status = server.client().Get(("/v1/jobs/" + id).c_str());
        return json::parse(status->body)["tiles_done"].get<int>() >= 2;
    }));
    auto res = server.client().Get(("/v1/jobs/" + id + "/image").c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("X-Job-State"), "running");
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-store");
    const auto image = decode_pfm(res->body);
    ASSERT_TRUE(image);
    ASSERT_EQ(image->width(), 256);
    // The first tile (the top-left one, with one thread) is rendered; the last is black.
    const Color first = image->at(0, 0);
    const Color last = image->at(255, 255);
    EXPECT_GT(first.x + first.y + first.z, 0);
    EXPECT_EQ(last, (Color{0, 0, 0}));
    server.client().Delete(("/v1/jobs/" + id).c_str());
}

TEST(Jobs, EventsCoverTheImageExactlyOnceThenDone) {
    TestServer server;
    // 100 x 70 in 32-pixel tiles: 4 x 3 tiles, the last column and row clipped.
    const std::string id = submit_job(server, sphere_scene(100, 70, 16));
    const std::vector<Event> events = read_events(server, id);
    ASSERT_EQ(events.size(), 13u);
    for (std::size_t i = 0; i + 1 < events.size(); ++i) {
        EXPECT_EQ(events[i].name, "tile");
        EXPECT_EQ(events[i].id, std::to_string(i + 1));
    }
    expect_tiles_cover_exactly_once(events, {0, 0, 100, 70});
    EXPECT_EQ(events.back().name, "done");
    EXPECT_EQ(events.back().id, "13");
    EXPECT_EQ(events.back().data["state"], "done");
    EXPECT_EQ(events.back().data["tiles_done"], 12);
}

TEST(Jobs, EventsOfARegionCoverTheRegion) {
    TestServer server;
    const std::string id = submit_job(server, sphere_scene(100, 70), "?region=10,5,50,40");
    const std::vector<Event> events = read_events(server, id);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().name, "done");
    expect_tiles_cover_exactly_once(events, {10, 5, 50, 40});
}

TEST(Jobs, ALateSubscriberGetsEveryTileThenTheEnd) {
    TestServer server;
    const std::string id = submit_job(server, sphere_scene(100, 70));
    EXPECT_EQ(wait_job(server, id)["state"], "done");
    const std::vector<Event> events = read_events(server, id);
    ASSERT_EQ(events.size(), 13u);
    expect_tiles_cover_exactly_once(events, {0, 0, 100, 70});
    EXPECT_EQ(events.back().name, "done");
    // Two subscribers see the same events in the same order.
    const std::vector<Event> again = read_events(server, id);
    ASSERT_EQ(again.size(), events.size());
    for (std::size_t i = 0; i < events.size(); ++i)
        EXPECT_EQ(again[i].data, events[i].data);
}

TEST(Jobs, LastEventIdResumesAfterItAndAfterTheEndAnswers204) {
    TestServer server;
    const std::string id = submit_job(server, sphere_scene(100, 70));
    EXPECT_EQ(wait_job(server, id)["state"], "done");
    const std::vector<Event> all = read_events(server, id);
    const std::vector<Event> rest = read_events(server, id, {{"Last-Event-ID", "5"}});
    ASSERT_EQ(rest.size(), all.size() - 5);
    EXPECT_EQ(rest.front().id, "6");
    EXPECT_EQ(rest.front().data, all[5].data);
    EXPECT_EQ(rest.back().name, "done");
    auto res =
        server.client().Get(("/v1/jobs/" + id + "/events").c_str(), {{"Last-Event-ID", "13"}});
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 204);
}

TEST(Jobs, DeleteCancelsARunningJobAndTheTracerStops) {
    TestServer server;
    const std::string id = submit_job(server, long_scene());
    ASSERT_TRUE(eventually([&] { return metric(server, "tessera_renders_in_flight") == 1; }));
    // A subscriber sees the stream end with `cancelled`.
    std::vector<Event> events;
    std::thread subscriber([&] { events = read_events(server, id); });
    auto res = server.client().Delete(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    const json status = json::parse(res->body);
    EXPECT_EQ(status["state"], "cancelled");
    EXPECT_LT(status["tiles_done"].get<int>(), 64);
    EXPECT_FALSE(status.contains("error"));
    EXPECT_TRUE(eventually([&] { return metric(server, "tessera_renders_in_flight") == 0; }));
    subscriber.join();
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().name, "cancelled");
    EXPECT_EQ(std::count_if(events.begin(), events.end(),
                            [](const Event& e) { return e.name != "tile"; }),
              1);
    // Cancelling again changes nothing; the job is still there, cancelled.
    res = server.client().Delete(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(json::parse(res->body)["state"], "cancelled");
}

TEST(Jobs, DeleteCancelsAQueuedJobAtOnce) {
    ServerOptions o = test_options();
    o.max_concurrent = 1;
    TestServer server(o);
    const std::string running = submit_job(server, long_scene());
    const std::string queued = submit_job(server, long_scene());
    auto res = server.client().Delete(("/v1/jobs/" + queued).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(json::parse(res->body)["state"], "cancelled");
    EXPECT_EQ(json::parse(res->body)["tiles_done"], 0);
    const std::vector<Event> events = read_events(server, queued);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].name, "cancelled");
    server.client().Delete(("/v1/jobs/" + running).c_str());
}

TEST(Jobs, AJobOverTheTimeLimitFails) {
    ServerOptions o = test_options();
    o.render_timeout_s = 1;
    TestServer server(o);
    const std::string id = submit_job(server, long_scene());
    const std::vector<Event> events = read_events(server, id);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().name, "failed");
    const json status = wait_job(server, id);
    EXPECT_EQ(status["state"], "failed");
    EXPECT_EQ(status["error"]["code"], "render_timeout");
    EXPECT_NE(status["error"]["message"].get<std::string>().find("--render-timeout-s"),
              std::string::npos);
    EXPECT_EQ(events.back().data["error"], status["error"]);
}

TEST(Jobs, FinishedJobsAreForgottenBeyondTheCount) {
    ServerOptions o = test_options();
    o.max_jobs = 2;
    TestServer server(o);
    std::vector<std::string> ids;
    for (int i = 0; i < 3; ++i) {
        ids.push_back(submit_job(server, sphere_scene(8, 8)));
        EXPECT_EQ(wait_job(server, ids.back())["state"], "done");
    }
    auto oldest = server.client().Get(("/v1/jobs/" + ids[0]).c_str());
    ASSERT_TRUE(oldest);
    EXPECT_EQ(oldest->status, 404);
    for (int i = 1; i < 3; ++i) {
        auto res = server.client().Get(("/v1/jobs/" + ids[i] + "/image").c_str());
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 200);
    }
    EXPECT_EQ(metric(server, "tessera_jobs_kept"), 2);
}

TEST(Jobs, FinishedJobsAreForgottenAfterTheirTime) {
    ServerOptions o = test_options();
    o.job_ttl_s = 1;
    TestServer server(o);
    const std::string id = submit_job(server, sphere_scene(8, 8));
    EXPECT_EQ(wait_job(server, id)["state"], "done");
    // Still there within its time, gone after it (polled: no timed assertion).
    ASSERT_TRUE(eventually([&] {
        auto res = server.client().Get(("/v1/jobs/" + id).c_str());
        return res && res->status == 404;
    }));
    EXPECT_EQ(metric(server, "tessera_jobs_kept"), 0);
}

TEST(Jobs, EventStreamsAreBoundedAndDoNotStarveOtherRequests) {
    ServerOptions o = test_options();
    o.max_streams = 2;
    TestServer server(o);
    const std::string id = submit_job(server, long_scene());
    std::vector<std::thread> subscribers;
    for (int i = 0; i < 2; ++i)
        subscribers.emplace_back([&] { read_events(server, id); });
    ASSERT_TRUE(eventually([&] { return metric(server, "tessera_event_streams") == 2; }));
    auto res = server.client().Get(("/v1/jobs/" + id + "/events").c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 503);
    EXPECT_TRUE(res->has_header("Retry-After"));
    EXPECT_NE(error_of(res)["message"].get<std::string>().find("--max-streams"), std::string::npos);
    // While streams and a render hold their workers, short requests are answered.
    for (const char* path : {"/healthz", "/metrics", "/v1/examples"}) {
        auto other = server.client().Get(path);
        ASSERT_TRUE(other) << path;
        EXPECT_EQ(other->status, 200) << path;
    }
    server.client().Delete(("/v1/jobs/" + id).c_str());
    for (std::thread& t : subscribers)
        t.join();
    EXPECT_TRUE(eventually([&] { return metric(server, "tessera_event_streams") == 0; }));
}

TEST(Jobs, ASubscriberThatGoesAwayFreesItsStream) {
    TestServer server;
    const std::string id = submit_job(server, long_scene());
    int received = 0;
    auto res = server.client().Get(("/v1/jobs/" + id + "/events").c_str(),
                                   [&](const char*, std::size_t) { return ++received < 2; });
    EXPECT_FALSE(res);  // the client stopped reading: cancelled on its side
    EXPECT_TRUE(eventually([&] { return metric(server, "tessera_event_streams") == 0; }));
    server.client().Delete(("/v1/jobs/" + id).c_str());
}

}  // namespace
}  // namespace tessera::server::test
