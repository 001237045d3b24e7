// A scene request's body in either form the API takes (docs/http-api.md "Files"): the scene
// itself, or multipart/form-data with a part named "scene" and one part per file the scene
// names, each part named by the file's relative path (curl -F scene=@scene.json
// -F models/spider.obj=@models/spider.obj). The server never opens a path of a scene: the
// files it reads are these parts.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "api_error.h"
#include "tessera/expected.h"
#include "tessera/scene_files.h"

namespace tessera::server {

// The files of a request by relative path, in the order of their names' bytes (the order
// the scene id hashes them in, tessera/client/scene_id.h).
using FileParts = std::map<std::string, std::string>;

struct SceneBody {
    std::string scene;         // the scene's text
    std::string content_type;  // the scene's: the request's, or its part's ("": sniffed)
    FileParts files;           // empty for a body that is the scene itself

    // Bytes of the scene and its files together.
    std::size_t size() const {
        std::size_t n = scene.size();
        for (const auto& [name, bytes] : files)
            n += bytes.size();
        return n;
    }
};

// Why `name` cannot name a file of a scene, or nothing when it can: a path relative to the
// scene, '/' between its parts, none of them empty, "." or "..", no backslash, no control
// character. So no part can name a file outside the scene's folder, whatever reads it.
std::optional<std::string> bad_file_path(std::string_view name);

// Collects the parts of a multipart body as cpp-httplib's multipart reader hands them over:
// begin() at each part's headers, append() for its bytes. A part that cannot be taken stops
// the read (both return false) with error() saying why, naming the part.
class MultipartCollector {
  public:
    bool begin(const std::string& name, const std::string& filename,
               const std::string& content_type);
    bool append(const char* data, std::size_t length);
    // Drops what was read (a body refused its share of the budget is read to its end).
    void drop();
    const std::optional<ApiError>& error() const { return error_; }
    // The body, once read: refused when it had no "scene" part.
    Expected<SceneBody, ApiError> finish() &&;

  private:
    SceneBody body_;
    std::set<std::string> names_;
    std::string* current_ = nullptr;
    bool has_scene_ = false;
    std::optional<ApiError> error_;
};

// The request's files as the scene's reader asks for them, noting which it asked for: so
// that the parts it never asked for are reported, not ignored.
class PartFiles {
  public:
    explicit PartFiles(const FileParts& files) : files_(files) {}
    // Valid as long as this object; copies a part's bytes on each ask.
    SceneFiles files();
    // The parts the reader never asked for, in name order.
    std::vector<std::string> unreferenced() const;

  private:
    const FileParts& files_;
    mutable std::mutex mutex_;  // a reader on several threads may ask from any of them
    std::set<std::string> asked_;
};

// The warning of a part sent but not named by the scene.
std::string unreferenced_part_warning(const std::string& name);

}  // namespace tessera::server
