// Scenes kept built (PUT /v1/scenes/ID, docs/http-api.md "Scenes"): Worlds by the SHA-256 of
// their scene's text, within a memory budget, so that the tiles of a heavy scene need only
// its id and a region. The least recently used scene goes first when room is needed, never
// one a render still holds; concurrent uploads of one id build it once; each scene is known
// only to the tokens that uploaded it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "api_error.h"
#include "metrics.h"
#include "request_checks.h"
#include "tessera/expected.h"
#include "tessera/world.h"

namespace tessera::server {

// A scene id: 64 lowercase hex digits, the SHA-256 of the scene's bytes, or with files of
// the scene and its files (tessera/client/scene_id.h, the client's very function).
bool is_scene_id(std::string_view id);
std::string scene_id_of(std::string_view bytes,
                        const std::map<std::string, std::string>& files = {});

// A scene built: its World, and what answers and the checks of its renders need.
struct KeptScene {
    std::string id;
    std::shared_ptr<const World> world;
    SceneCost cost;
    Transfer transfer = Transfer::srgb;
    int samples = 1;  // camera samples per pixel at most (render.samples, or adaptive max)
    std::size_t lights = 0;
    // What reading it replaced or left out: its answers and every render of it by id say so.
    std::vector<SceneWarning> warnings;
};

// The scene as the API answers it: {"id", "width", "height", "triangles", "build_ms",
// "bytes", "kept", "samples", "lights", "warnings"} (warnings_answer.h).
nlohmann::json kept_scene_json(const KeptScene& scene, bool kept);

class SceneCache {
  public:
    // What an entry costs besides its World: the id, the owners, the map and list nodes.
    static constexpr std::uint64_t kEntryBytes = 1024;

    explicit SceneCache(std::uint64_t budget_bytes);
    SceneCache(const SceneCache&) = delete;
    SceneCache& operator=(const SceneCache&) = delete;

    using Build = std::function<Expected<std::shared_ptr<const KeptScene>, ApiError>()>;

    struct Upload {
        std::shared_ptr<const KeptScene> scene;
        bool created = false;  // built by this call, or new to this owner (201, else 200)
        bool kept = false;     // false: larger than the budget (or all of it in use)
    };

    // The scene `id` for `owner`: the kept one; else the one an upload in progress builds,
    // waited for (its error, if it fails, is this call's too: the same bytes fail the same
    // way); else built now by `build`, and kept if it fits.
    Expected<Upload, ApiError> upload(const std::string& id, const std::string& owner,
                                      const Build& build);

    // The kept scene, if `owner` uploaded it (nothing otherwise, as for an unknown id); a hit
    // makes it the most recently used.
    std::shared_ptr<const KeptScene> find(std::string_view id, std::string_view owner);

    // `owner` forgets the scene; the last owner's forgetting drops it from the cache (a render
    // that holds its World keeps that alive until it ends). Nothing when it was not owner's.
    std::shared_ptr<const KeptScene> forget(std::string_view id, std::string_view owner);

    SceneCacheCounts counts() const;

  private:
    struct Entry {
        std::shared_ptr<const KeptScene> scene;
        std::uint64_t bytes = 0;
        std::set<std::string, std::less<>> owners;
        std::list<std::string>::iterator recent;  // its place in recent_
    };
    // An upload in progress: the others that ask for its id wait for it.
    struct Pending {
        bool done = false;
        std::optional<ApiError> error;
        std::shared_ptr<const KeptScene> scene;
        bool kept = false;
    };
    using Entries = std::map<std::string, Entry, std::less<>>;

    // Keeps the scene if it fits, evicting the least recently used scenes no render holds.
    bool keep_locked(const std::string& id, const std::string& owner,
                     const std::shared_ptr<const KeptScene>& scene);
    void erase_locked(Entries::iterator it);

    const std::uint64_t budget_;
    mutable std::mutex mutex_;
    std::condition_variable built_;  // a Pending is done
    Entries entries_;
    std::list<std::string> recent_;  // ids, the most recently used first
    std::map<std::string, std::shared_ptr<Pending>, std::less<>> pending_;
    std::uint64_t bytes_ = 0;
    std::uint64_t hits_ = 0;
    std::uint64_t misses_ = 0;
    std::uint64_t evictions_ = 0;
    std::uint64_t builds_ = 0;
};

}  // namespace tessera::server
