// The cache of kept scenes on its own: least-recently-used eviction within the budget, never
// of a scene a render holds; a scene over the budget answered but not kept; one build for
// concurrent uploads of an id (and one error for all when it fails); owners; forgetting a
// scene a render still holds.
#include "scene_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tessera/scene_json.h"

namespace tessera::server {
namespace {

// A small scene, `n` telling it from the others (their Worlds are all of one size). The tests
// hold ids and Worlds, never a KeptScene, since a held KeptScene is one in use.
std::string scene_text(int n) {
    return R"({"image": {"width": 8, "height": 8}, "lights": [{"type": "point", "position": [0, 5, -5]}],
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": )" +
           std::to_string(n + 1) + "}]}";
}

std::string id_of(int n) {
    return scene_id_of(scene_text(n));
}

std::shared_ptr<const KeptScene> kept_scene(int n) {
    auto scene = parse_valid_scene(scene_text(n));
    EXPECT_TRUE(scene);
    auto kept = std::make_shared<KeptScene>();
    kept->id = id_of(n);
    kept->cost = scene_cost(scene->scene());
    kept->world = std::make_shared<const World>(*scene, 1);
    return kept;
}

// What one of these scenes costs the budget.
std::uint64_t entry_bytes() {
    return kept_scene(0)->world->info().bytes + SceneCache::kEntryBytes;
}

SceneCache::Build built(int n) {
    return [n] { return Expected<std::shared_ptr<const KeptScene>, ApiError>(kept_scene(n)); };
}

// Uploads scene `n` for `owner`: the World as the upload answered it (held: a render of it),
// and whether it was kept.
std::pair<std::shared_ptr<const World>, bool> put(SceneCache& cache, int n,
                                                  const std::string& owner = "") {
    auto uploaded = cache.upload(id_of(n), owner, built(n));
    EXPECT_TRUE(uploaded);
    if (!uploaded) return {nullptr, false};
    return {uploaded->scene->world, uploaded->kept};
}

bool kept(SceneCache& cache, int n, const std::string& owner = "") {
    return put(cache, n, owner).second;
}

TEST(SceneCache, SceneIdsAreTheLowercaseHexSha256) {
    EXPECT_EQ(scene_id_of("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_TRUE(is_scene_id(scene_id_of("")));
    EXPECT_FALSE(is_scene_id("BA7816BF8F01CFEA414140DE5DAE2223B00361A396177A9CB410FF61F20015AD"));
    EXPECT_FALSE(is_scene_id("ba7816bf"));
    EXPECT_FALSE(is_scene_id(std::string(63, 'a') + "g"));
}

TEST(SceneCache, TheLeastRecentlyUsedSceneIsEvictedForRoom) {
    const std::uint64_t one = entry_bytes();
    SceneCache cache(2 * one + one / 2);  // room for two, not three
    ASSERT_TRUE(kept(cache, 0));
    ASSERT_TRUE(kept(cache, 1));
    ASSERT_TRUE(cache.find(id_of(0), ""));  // 0 is now the more recently used
    ASSERT_TRUE(kept(cache, 2));
    EXPECT_TRUE(cache.find(id_of(0), ""));
    EXPECT_FALSE(cache.find(id_of(1), ""));
    EXPECT_TRUE(cache.find(id_of(2), ""));
    const SceneCacheCounts counts = cache.counts();
    EXPECT_EQ(counts.evictions, 1u);
    EXPECT_EQ(counts.scenes, 2u);
    EXPECT_EQ(counts.bytes, 2 * one);
    EXPECT_EQ(counts.budget_bytes, 2 * one + one / 2);
    EXPECT_EQ(counts.builds, 3u);
    EXPECT_EQ(counts.hits, 3u);    // find 0, 0, 2
    EXPECT_EQ(counts.misses, 4u);  // three uploads that built, find 1
}

TEST(SceneCache, ASceneARenderHoldsIsNeverEvicted) {
    const std::uint64_t one = entry_bytes();
    SceneCache cache(2 * one + one / 2);
    // A render of scene 0 holds its World (RenderRequest::world), as a job does until it ends.
    auto [rendering, kept0] = put(cache, 0);
    ASSERT_TRUE(kept0);
    ASSERT_TRUE(kept(cache, 1));
    ASSERT_TRUE(kept(cache, 2));  // 0 is the least recently used, but in use: 1 goes
    EXPECT_EQ(cache.counts().evictions, 1u);
    EXPECT_TRUE(cache.find(id_of(0), ""));
    EXPECT_FALSE(cache.find(id_of(1), ""));

    // With every kept scene in use, a new one is answered but not kept.
    auto [also, kept2] = put(cache, 2);
    ASSERT_TRUE(kept2);
    EXPECT_FALSE(kept(cache, 3));
    EXPECT_TRUE(cache.find(id_of(0), ""));
    EXPECT_TRUE(cache.find(id_of(2), ""));
    EXPECT_FALSE(cache.find(id_of(3), ""));
    EXPECT_EQ(cache.counts().evictions, 1u);

    // Once the render ends, its scene can go.
    rendering.reset();
    ASSERT_TRUE(cache.find(id_of(2), ""));  // 2 the most recent: 0 is the one to go
    EXPECT_TRUE(kept(cache, 3));
    EXPECT_FALSE(cache.find(id_of(0), ""));
    EXPECT_TRUE(cache.find(id_of(2), ""));
    EXPECT_EQ(cache.counts().evictions, 2u);
}

TEST(SceneCache, ASceneLargerThanTheBudgetIsAnsweredButNotKept) {
    SceneCache cache(entry_bytes() - 1);
    auto uploaded = cache.upload(id_of(0), "", built(0));
    ASSERT_TRUE(uploaded);
    EXPECT_TRUE(uploaded->created);
    EXPECT_FALSE(uploaded->kept);
    EXPECT_EQ(uploaded->scene->id, id_of(0));
    EXPECT_EQ(kept_scene_json(*uploaded->scene, uploaded->kept)["kept"], false);
    EXPECT_FALSE(cache.find(id_of(0), ""));
    EXPECT_EQ(cache.counts().scenes, 0u);
    EXPECT_EQ(cache.counts().bytes, 0u);

    SceneCache none(0);  // --scene-cache-mb 0 keeps nothing
    EXPECT_FALSE(kept(none, 0));
}

using Result = std::optional<Expected<SceneCache::Upload, ApiError>>;

// Two uploads of `id` at once: the second starts while the first's build runs (it waits 100
// ms there), so that it finds the build in progress; `outcome` is the build's result, and
// `builds` counts the builds.
std::pair<Result, Result> two_at_once(SceneCache& cache, const std::string& id,
                                      const SceneCache::Build& outcome, std::atomic<int>& builds) {
    std::atomic<bool> building{false}, release{false};
    const SceneCache::Build slow = [&] {
        ++builds;
        building = true;
        while (!release)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        return outcome();
    };
    Result first, second;
    std::thread one([&] { first.emplace(cache.upload(id, "", slow)); });
    while (!building)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::thread two([&] { second.emplace(cache.upload(id, "", slow)); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    release = true;
    one.join();
    two.join();
    return {std::move(first), std::move(second)};
}

TEST(SceneCache, ConcurrentUploadsOfAnIdBuildItOnce) {
    SceneCache cache(std::uint64_t{1} << 30);
    std::atomic<int> builds{0};
    auto [first, second] = two_at_once(cache, id_of(0), built(0), builds);
    EXPECT_EQ(builds, 1);
    ASSERT_TRUE(*first);
    ASSERT_TRUE(*second);
    EXPECT_TRUE((*first)->created);
    EXPECT_FALSE((*second)->created);
    EXPECT_EQ((*first)->scene, (*second)->scene);
    EXPECT_EQ(cache.counts().builds, 1u);
}

TEST(SceneCache, AFailedBuildGivesEveryWaiterItsErrorAndKeepsNothing) {
    SceneCache cache(std::uint64_t{1} << 30);
    const std::string id = scene_id_of("not a scene");
    std::atomic<int> builds{0};
    const auto failing = [] {
        return Expected<std::shared_ptr<const KeptScene>, ApiError>(
            Unexpected{bad_request("at line 1: not JSON")});
    };
    auto [first, second] = two_at_once(cache, id, failing, builds);
    EXPECT_EQ(builds, 1);
    ASSERT_FALSE(*first);
    ASSERT_FALSE(*second);
    EXPECT_EQ(first->error().message, "at line 1: not JSON");
    EXPECT_EQ(second->error().message, "at line 1: not JSON");
    EXPECT_FALSE(cache.find(id, ""));
    EXPECT_EQ(cache.counts().builds, 0u);
    EXPECT_EQ(cache.counts().scenes, 0u);
}

TEST(SceneCache, ASceneIsKnownOnlyToItsOwners) {
    SceneCache cache(std::uint64_t{1} << 30);
    const std::string a = id_of(0);
    ASSERT_TRUE(kept(cache, 0, "alpha"));
    EXPECT_TRUE(cache.find(a, "alpha"));
    EXPECT_FALSE(cache.find(a, "beta"));
    EXPECT_FALSE(cache.forget(a, "beta"));
    // Another owner's upload of the same bytes is new to it (201), and builds nothing.
    auto again = cache.upload(a, "beta", built(0));
    ASSERT_TRUE(again);
    EXPECT_TRUE(again->created);
    EXPECT_EQ(cache.counts().builds, 1u);
    auto same = cache.upload(a, "beta", built(0));
    ASSERT_TRUE(same);
    EXPECT_FALSE(same->created);
    // Each forgets it for itself; the last one drops it.
    EXPECT_TRUE(cache.forget(a, "alpha"));
    EXPECT_FALSE(cache.find(a, "alpha"));
    EXPECT_TRUE(cache.find(a, "beta"));
    EXPECT_TRUE(cache.forget(a, "beta"));
    EXPECT_EQ(cache.counts().scenes, 0u);
    EXPECT_EQ(cache.counts().bytes, 0u);
}

TEST(SceneCache, AForgottenSceneLivesOnWhileARenderHoldsIt) {
    SceneCache cache(std::uint64_t{1} << 30);
    auto [rendering, kept0] = put(cache, 0);
    ASSERT_TRUE(kept0);
    const std::weak_ptr<const World> world = rendering;
    EXPECT_TRUE(cache.forget(id_of(0), ""));
    EXPECT_FALSE(cache.find(id_of(0), ""));
    EXPECT_FALSE(world.expired());
    rendering.reset();
    EXPECT_TRUE(world.expired());
}

}  // namespace
}  // namespace tessera::server
