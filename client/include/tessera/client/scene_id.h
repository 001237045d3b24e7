// A scene's id on the servers: the lowercase hex SHA-256 of its text's bytes, so that any
// client names the same scene the same way and a server can check what it was sent.
#pragma once

#include <string>
#include <string_view>

namespace tessera::client {

// 64 lowercase hex digits.
std::string scene_id(std::string_view text);

}  // namespace tessera::client
