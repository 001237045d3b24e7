#include "multipart_request.h"

#include <algorithm>

namespace tessera::client {
namespace {

bool contains(std::string_view bytes, std::string_view what) {
    return bytes.find(what) != std::string_view::npos;
}

}  // namespace

std::optional<std::string> unsendable_part_name(std::string_view name) {
    for (const char c : name) {
        if (c == '"') return "a '\"' in the path cannot be sent as a part's name; rename it";
        if (c == '\r' || c == '\n') return "a line break in the path cannot be sent";
    }
    return std::nullopt;
}

MultipartRequest::MultipartRequest(std::string_view scene, std::string_view scene_type,
                                   const SceneFileParts& files) {
    // A boundary no part contains: a fixed stem, numbered until none does.
    std::string boundary;
    for (int n = 0;; ++n) {
        boundary = "tessera-scene-parts-" + std::to_string(n);
        const std::string delimiter = "--" + boundary;
        bool clash = contains(scene, delimiter);
        for (const auto& [name, bytes] : files)
            clash = clash || contains(bytes, delimiter);
        if (!clash) break;
    }
    content_type_ = "multipart/form-data; boundary=" + boundary;
    // Reserved up front: pieces_ holds views of owned_'s strings.
    owned_.reserve(2 * files.size() + 3);
    const auto part = [&](std::string_view name, std::string_view type, std::string_view bytes) {
        add_owned("--" + boundary + "\r\nContent-Disposition: form-data; name=\"" +
                  std::string(name) + "\"; filename=\"" + std::string(name) +
                  "\"\r\nContent-Type: " + std::string(type) + "\r\n\r\n");
        add(bytes);
        add_owned("\r\n");
    };
    part("scene", scene_type, scene);
    for (const auto& [name, bytes] : files)
        part(name, "application/octet-stream", bytes);
    add_owned("--" + boundary + "--\r\n");
}

void MultipartRequest::add(std::string_view bytes) {
    if (bytes.empty()) return;
    starts_.push_back(size_);
    pieces_.push_back(bytes);
    size_ += bytes.size();
}

void MultipartRequest::add_owned(std::string text) {
    owned_.push_back(std::move(text));
    add(owned_.back());
}

bool MultipartRequest::write(std::size_t offset, std::size_t length,
                             const std::function<bool(const char*, std::size_t)>& write) const {
    if (offset >= size_) return true;
    // The piece that holds `offset`, then on until `length` bytes are out.
    std::size_t i =
        static_cast<std::size_t>(std::upper_bound(starts_.begin(), starts_.end(), offset) -
                                 starts_.begin()) -
        1;
    while (length > 0 && i < pieces_.size()) {
        const std::size_t within = offset - starts_[i];
        const std::size_t n = std::min(length, pieces_[i].size() - within);
        if (!write(pieces_[i].data() + within, n)) return false;
        offset += n;
        length -= n;
        ++i;
    }
    return true;
}

}  // namespace tessera::client
