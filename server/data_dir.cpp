#include "data_dir.h"

namespace tessera::server {

namespace fs = std::filesystem;

std::string first_existing_dir(const std::vector<fs::path>& candidates) {
    std::error_code ec;
    for (const fs::path& candidate : candidates) {
        if (fs::is_directory(candidate, ec)) return fs::weakly_canonical(candidate, ec).string();
    }
    return {};
}

std::string default_data_dir(std::string_view name, const fs::path& in_repo,
                             std::string_view source_dir) {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    std::vector<fs::path> candidates;
    if (!ec) {
        const fs::path dir = exe.parent_path();
        candidates = {dir / name, dir / ".." / "share" / "tessera" / name,
                      dir / ".." / ".." / ".." / in_repo};
    }
    if (!source_dir.empty()) candidates.emplace_back(source_dir);
    return first_existing_dir(candidates);
}

}  // namespace tessera::server
