#include "scene_cache.h"

#include <new>

#include "tessera/client/scene_id.h"
#include "warnings_answer.h"

namespace tessera::server {

bool is_scene_id(std::string_view id) {
    if (id.size() != 64) return false;
    for (const char c : id) {
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    }
    return true;
}

std::string scene_id_of(std::string_view bytes, const std::map<std::string, std::string>& files) {
    return client::scene_id(bytes, files);
}

nlohmann::json kept_scene_json(const KeptScene& scene, bool kept) {
    const WorldInfo& info = scene.world->info();
    nlohmann::json answer = {{"id", scene.id},
                             {"width", scene.cost.image.width},
                             {"height", scene.cost.image.height},
                             {"triangles", info.triangles},
                             {"build_ms", info.build_ms},
                             {"bytes", info.bytes},
                             {"kept", kept},
                             {"samples", scene.samples},
                             {"lights", scene.lights}};
    add_warnings(answer, scene.warnings);
    return answer;
}

SceneCache::SceneCache(std::uint64_t budget_bytes) : budget_(budget_bytes) {}

Expected<SceneCache::Upload, ApiError> SceneCache::upload(const std::string& id,
                                                          const std::string& owner,
                                                          const Build& build) {
    std::unique_lock lock(mutex_);
    while (true) {
        if (const auto it = entries_.find(id); it != entries_.end()) {
            ++hits_;
            recent_.splice(recent_.begin(), recent_, it->second.recent);
            const bool added = it->second.owners.insert(owner).second;
            return Upload{it->second.scene, added, true};
        }
        const auto p = pending_.find(id);
        if (p == pending_.end()) break;
        const std::shared_ptr<Pending> pending = p->second;
        built_.wait(lock, [&] { return pending->done; });
        if (pending->error) return Unexpected{*pending->error};
        if (!pending->kept) {
            ++hits_;
            return Upload{pending->scene, false, false};
        }
        // Kept: found above (or, dropped since, built again).
    }
    ++misses_;
    const auto pending = std::make_shared<Pending>();
    pending_.emplace(id, pending);
    lock.unlock();
    // Whatever happens, the waiters are woken with the outcome.
    std::optional<Expected<std::shared_ptr<const KeptScene>, ApiError>> result;
    try {
        result.emplace(build());
    } catch (const std::bad_alloc&) {
        result.emplace(Unexpected{out_of_memory()});
    } catch (const std::exception& e) {
        result.emplace(Unexpected{internal(e.what())});
    }
    lock.lock();
    pending_.erase(id);
    pending->done = true;
    if (*result) {
        ++builds_;
        pending->scene = **result;
        pending->kept = keep_locked(id, owner, pending->scene);
    } else {
        pending->error = result->error();
    }
    built_.notify_all();
    if (pending->error) return Unexpected{*pending->error};
    return Upload{pending->scene, true, pending->kept};
}

bool SceneCache::keep_locked(const std::string& id, const std::string& owner,
                             const std::shared_ptr<const KeptScene>& scene) {
    std::uint64_t need = scene->world->info().bytes + kEntryBytes;
    for (const SceneWarning& w : scene->warnings)
        need += sizeof w + w.path.size() + w.message.size();
    if (need > budget_) return false;
    // The least recently used first; a scene whose World a render (or an answer being made)
    // holds is passed over.
    auto victim = recent_.end();
    while (bytes_ + need > budget_ && victim != recent_.begin()) {
        --victim;
        const auto it = entries_.find(*victim);
        const auto& held = it->second.scene;
        if (held.use_count() > 1 || held->world.use_count() > 1) continue;
        victim = std::next(victim);  // erasing invalidates only the victim's own iterator
        erase_locked(it);
        ++evictions_;
    }
    if (bytes_ + need > budget_) return false;
    recent_.push_front(id);
    Entry entry{scene, need, {owner}, recent_.begin()};
    entries_.emplace(id, std::move(entry));
    bytes_ += need;
    return true;
}

void SceneCache::erase_locked(Entries::iterator it) {
    bytes_ -= it->second.bytes;
    recent_.erase(it->second.recent);
    entries_.erase(it);
}

std::shared_ptr<const KeptScene> SceneCache::find(std::string_view id, std::string_view owner) {
    const std::lock_guard lock(mutex_);
    const auto it = entries_.find(id);
    if (it == entries_.end() || !it->second.owners.contains(owner)) {
        ++misses_;
        return nullptr;
    }
    ++hits_;
    recent_.splice(recent_.begin(), recent_, it->second.recent);
    return it->second.scene;
}

std::shared_ptr<const KeptScene> SceneCache::forget(std::string_view id, std::string_view owner) {
    const std::lock_guard lock(mutex_);
    const auto it = entries_.find(id);
    if (it == entries_.end()) return nullptr;
    const auto mine = it->second.owners.find(owner);
    if (mine == it->second.owners.end()) return nullptr;
    std::shared_ptr<const KeptScene> scene = it->second.scene;
    it->second.owners.erase(mine);
    if (it->second.owners.empty()) erase_locked(it);
    return scene;
}

SceneCacheCounts SceneCache::counts() const {
    const std::lock_guard lock(mutex_);
    return {bytes_, entries_.size(), budget_, hits_, misses_, evictions_, builds_};
}

}  // namespace tessera::server
