// The body of a scene request with files (docs/http-api.md "Files"): multipart/form-data, a
// part named "scene" and one part per file named by its relative path, streamed from the
// scene's and the files' own bytes (no copy of a large scene).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/client/scene_id.h"

namespace tessera::client {

// Why a file's path cannot be a part's name in a Content-Disposition header (a quote, a
// line break), or nothing when it can.
std::optional<std::string> unsendable_part_name(std::string_view name);

class MultipartRequest {
  public:
    // `scene_type`: the scene part's Content-Type. The parts refer to the bytes given, which
    // must outlive this object.
    MultipartRequest(std::string_view scene, std::string_view scene_type,
                     const SceneFileParts& files);
    // Its pieces point into its own strings: not copied.
    MultipartRequest(const MultipartRequest&) = delete;
    MultipartRequest& operator=(const MultipartRequest&) = delete;

    // "multipart/form-data; boundary=...": a boundary that no part's bytes contain.
    const std::string& content_type() const { return content_type_; }
    std::size_t size() const { return size_; }
    // Hands `write` the body's bytes from `offset` on, at most `length` of them.
    bool write(std::size_t offset, std::size_t length,
               const std::function<bool(const char*, std::size_t)>& write) const;

  private:
    void add(std::string_view bytes);
    void add_owned(std::string text);

    std::string content_type_;
    std::vector<std::string> owned_;  // the boundaries and part headers
    std::vector<std::string_view> pieces_;
    std::vector<std::size_t> starts_;  // of each piece in the body
    std::size_t size_ = 0;
};

}  // namespace tessera::client
