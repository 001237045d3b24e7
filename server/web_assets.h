// The files of the web page (server/web/), embedded in the binary at build time by
// server/web_embed.cmake: GET / and its scripts and styles are answered from memory, never
// from a file, so the server needs nothing beside itself to serve the page.
#pragma once

#include <span>
#include <string_view>

namespace tessera::server {

struct WebAsset {
    std::string_view path;          // the URL path: "/" for index.html, else "/NAME"
    std::string_view content_type;  // "text/html; charset=utf-8", "text/javascript; ..."
    std::string_view body;
    std::string_view etag;  // quoted, from the file's SHA-256: "\"0123456789abcdef\""
};

// Every embedded file, "/" first.
std::span<const WebAsset> web_assets();

}  // namespace tessera::server
