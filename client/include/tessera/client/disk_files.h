// The files a scene names (a mesh's "file", an OBJ's mtllib, a texture), read from disk in the
// scene's folder: what the command line renders with, and what it sends to servers beside the
// scene (docs/http-api.md "Files").
#pragma once

#include <mutex>
#include <string>
#include <string_view>

#include "tessera/client/scene_id.h"
#include "tessera/scene_files.h"

namespace tessera::client {

// Whether the scene's text may name a file: it has a "file" or "texture" key, an OBJ text
// with mtllib, or a \u escape (which may spell such a key). Cheap, and never false for a
// JSON scene that names one, so that a scene without files is sent as it is, unparsed.
bool may_name_files(std::string_view scene_text);

// SceneFiles over the folder `folder` ("" or "." for the working directory): each file asked
// for is read once and kept, by its path relative to the folder.
class DiskFiles {
  public:
    explicit DiskFiles(std::string folder);
    DiskFiles(const DiskFiles&) = delete;
    DiskFiles& operator=(const DiskFiles&) = delete;

    // Valid as long as this object.
    SceneFiles files();
    // Every file read so far (one that was asked for but missing is not here).
    SceneFileParts read() const;

  private:
    std::string folder_;
    mutable std::mutex mutex_;
    SceneFileParts read_;
};

// The folder of a scene path ("" for a bare name, or "-" for standard input).
std::string folder_of_scene(const std::string& path);

}  // namespace tessera::client
