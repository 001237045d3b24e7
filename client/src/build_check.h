// The renderer builds that answered one distributed render. Tiles of two builds could differ
// in their bytes, so stitching across builds is refused unless the caller allows it; the check
// is per answer, for the replicas behind one balancer URL may differ.
#pragma once

#include <mutex>
#include <optional>
#include <string>

namespace tessera::client {

class BuildCheck {
  public:
    explicit BuildCheck(bool allow_mixed) : allow_mixed_(allow_mixed) {}

    // Records an answer of `server` with its X-Tessera-Version and X-Tessera-Build (empty when
    // absent); says why the render must stop when it is not the build that answered first.
    std::optional<std::string> record(const std::string& server, const std::string& version,
                                      const std::string& build);

  private:
    struct Seen {
        std::string server, version, build;
    };
    const bool allow_mixed_;
    std::mutex mutex_;
    std::optional<Seen> first_;
};

}  // namespace tessera::client
