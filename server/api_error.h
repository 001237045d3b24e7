// Every way a request can be refused or a render can fail, as one value, and the one place
// where such a value becomes an HTTP status and the error body of docs/http-api.md:
//   {"error": {"code": "...", "message": "...", "path"?: "...", "line"?: N, "column"?: N}}
// Handlers only pass ApiError values along; none of them formats an error.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "tessera/error.h"

namespace httplib {
struct Response;
}

namespace tessera::server {

struct ApiError {
    int status = 500;
    std::string code;     // "invalid_scene", "over_limit", ... (docs/http-api.md lists them)
    std::string message;  // one sentence, place first where there is one
    std::string path;     // JSON Pointer into the scene, when a place in it is at fault
    int line = 0;         // 1-based, for malformed JSON or NFF; 0: none
    int column = 0;
    int retry_after_s = 0;      // 503: the Retry-After header
    std::string allow;          // 405: the Allow header
    bool authenticate = false;  // 401: WWW-Authenticate: Bearer
};

// A scene the library refused: malformed JSON or NFF is 400, a broken rule 422.
ApiError scene_refused(const SceneError& e);

ApiError bad_request(std::string message);
ApiError not_found(std::string message);
ApiError method_not_allowed(std::string_view method, std::string_view path, std::string allow);
// A body over --max-body-mb; `size` is the Content-Length when known (0: not known).
ApiError body_too_large(std::uint64_t size, std::uint64_t limit);
// A request over one of the limits; the message names the limit and its value.
ApiError over_limit(std::string message, std::string path = {});
ApiError render_timeout(int limit_s);
// The request (headers and body) did not arrive within --request-timeout-s: a slow client.
ApiError request_timeout(int limit_s);
// The request line and headers passed their limit of bytes.
ApiError headers_too_large(std::size_t limit_bytes);
ApiError busy(int retry_after_s);                         // every render slot and queue place taken
ApiError too_many_streams(int limit, int retry_after_s);  // --max-streams event streams open
ApiError bodies_busy(int retry_after_s);                  // the bodies' memory budget is taken
ApiError too_many_images(int limit, int retry_after_s);   // job image answers in flight
ApiError draining(int retry_after_s);                     // shutting down: no new work
ApiError out_of_memory();
// Kept scenes (PUT /v1/scenes/ID): an id that is not 64 lowercase hex digits (400); a body
// whose SHA-256 is not its id (422); an id not kept, or not this token's (404); and a render
// that names a kept scene and sends one too (400).
ApiError bad_scene_id(std::string_view id);
ApiError scene_hash_mismatch(std::string_view id, std::string_view computed);
ApiError scene_not_found(std::string_view id);
ApiError scene_and_body(std::string_view id);
// A multipart body's part that cannot be taken (a name that is no relative path, a part
// given twice, no "scene" part): 400, the part named.
ApiError bad_part(std::string_view name, std::string_view why);
ApiError client_closed();  // only for the log and metrics: nobody is left to read it
// Something that should not happen. `what` (a library's message, which can name files or
// internals) goes only to standard error, under a short id; the client gets that id alone.
ApiError internal(std::string_view what);
// --token-file is set and the request has no valid `Authorization: Bearer TOKEN`.
ApiError unauthorized(bool token_sent);
// A Range header of more than one range (multipart answers multiply a body: refused).
ApiError multiple_ranges(std::size_t count);
// The error for a status cpp-httplib answered by itself (a request it could not read, a URI
// too long, an unsupported encoding...), when nothing of ours filled the body.
ApiError library_status(int status);

// {"code": ..., "message": ..., "path"?: ..., "line"?: ..., "column"?: ...}
nlohmann::json error_object(const ApiError& e);

// Writes the error as the answer: status, Retry-After / Allow, and the JSON body.
void write_error(httplib::Response& res, const ApiError& e);

}  // namespace tessera::server
