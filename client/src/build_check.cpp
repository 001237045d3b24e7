#include "build_check.h"

#include "tessera/client/terminal_text.h"

namespace tessera::client {
namespace {

std::string describe(const std::string& version, const std::string& build) {
    return "version " + (version.empty() ? std::string("(none)") : escape_for_terminal(version)) +
           ", build " + (build.empty() ? std::string("(none)") : escape_for_terminal(build));
}

}  // namespace

std::optional<std::string> BuildCheck::record(const std::string& server, const std::string& version,
                                              const std::string& build) {
    std::lock_guard lock(mutex_);
    if (!first_) {
        first_ = Seen{server, version, build};
        return std::nullopt;
    }
    if (allow_mixed_ || (first_->version == version && first_->build == build)) return std::nullopt;
    return "servers of different builds, whose tiles could differ: " + first_->server + " (" +
           describe(first_->version, first_->build) + ") and " + server + " (" +
           describe(version, build) + "); --allow-mixed-builds stitches them anyway";
}

}  // namespace tessera::client
