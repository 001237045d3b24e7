#include "tessera/client/disk_files.h"

#include <filesystem>
#include <fstream>
#include <iterator>

namespace tessera::client {

bool may_name_files(std::string_view text) {
    // A \u escape anywhere may spell a key ("\u0066ile"): such a scene is parsed to know.
    return text.find("\"file\"") != std::string_view::npos ||
           text.find("\"texture\"") != std::string_view::npos ||
           text.find("mtllib") != std::string_view::npos ||
           text.find("\\u") != std::string_view::npos;
}

DiskFiles::DiskFiles(std::string folder) : folder_(std::move(folder)) {
    if (folder_ == ".") folder_.clear();
    if (!folder_.empty() && folder_.back() != '/') folder_ += '/';
}

SceneFiles DiskFiles::files() {
    return [this](const std::string& path) -> std::optional<std::string> {
        {
            const std::lock_guard lock(mutex_);
            if (const auto it = read_.find(path); it != read_.end()) return it->second;
        }
        // The path is relative and checked by the reader (no "..", not absolute). Regular
        // files only (links followed): a FIFO or a device would never end.
        std::error_code error;
        if (!std::filesystem::is_regular_file(folder_ + path, error)) return std::nullopt;
        std::ifstream in(folder_ + path, std::ios::binary);
        if (!in) return std::nullopt;
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (in.bad()) return std::nullopt;
        const std::lock_guard lock(mutex_);
        read_.emplace(path, bytes);
        return bytes;
    };
}

SceneFileParts DiskFiles::read() const {
    const std::lock_guard lock(mutex_);
    return read_;
}

std::string folder_of_scene(const std::string& path) {
    if (path == "-") return {};
    const std::size_t slash = path.rfind('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

}  // namespace tessera::client
