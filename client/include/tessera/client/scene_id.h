// A scene's id on the servers, so that any client names the same scene the same way and a
// server can check what it was sent. It covers every byte that shapes the image: the scene's
// text, and the files it names (a mesh's OBJ, its MTL, textures) where it names any
// (docs/http-api.md "The scene id"). The one definition, linked by the client and the server.
#pragma once

#include <map>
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

}  // namespace tessera::client
