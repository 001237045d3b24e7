// A scene's id on the servers, so that any client names the same scene the same way and a
// server can check what it was sent. It covers every byte that shapes the image: the scene's
// text, and the files it names (a mesh's OBJ, its MTL, textures) where it names any
// (docs/http-api.md "The scene id"). The one definition, linked by the client and the server.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace tessera::client {

// The files sent with a scene, by their relative paths (a multipart request's parts besides
// "scene"), in the order of their names' bytes.
using SceneFileParts = std::map<std::string, std::string>;

// 64 lowercase hex digits. Without files: the SHA-256 of the text's bytes. With files: the
// SHA-256 of "tessera-scene-files/1\n", then the text as a netstring ("LEN:BYTES,", LEN in
// decimal), then for each file in name order its name and its bytes, each as a netstring.
std::string scene_id(std::string_view text);
std::string scene_id(std::string_view text, const SceneFileParts& files);

// scene_id(text) of a text given piece by piece: a server hashes an upload as it arrives,
// while it waits for the rest, rather than reading all of it again once it is in.
class TextIdHasher {
  public:
    TextIdHasher();
    ~TextIdHasher();
    TextIdHasher(const TextIdHasher&) = delete;
    TextIdHasher& operator=(const TextIdHasher&) = delete;

    void add(std::string_view bytes);
    // The id of everything added; once, after the last add().
    std::string id();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tessera::client
