// Where a request says it comes from, checked before routing (docs/http-api.md, "Origins and
// hosts"): a browser page of another site may not change anything here (its forms and no-cors
// fetches need no preflight), and on a loopback bind a name that merely resolves to 127.0.0.1
// (DNS rebinding) gets no answer. Tools that send no Origin (curl) are not browsers and pass.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api_error.h"

namespace tessera::server {

// 127.0.0.0/8, ::1 or localhost: a listen address only this machine can reach.
bool is_loopback_address(std::string_view host);

// On a loopback bind: the Host header must name the loopback (localhost, 127.x.x.x, [::1],
// any port) or one of `allowed` (case-insensitive, without port). No Host at all (HTTP/1.0)
// passes: browsers always send one.
std::optional<ApiError> check_host(std::string_view host_header,
                                   const std::vector<std::string>& allowed);

// POST, PUT, DELETE and PATCH only: refused when Sec-Fetch-Site is cross-site or same-site, or
// when an Origin is sent that is not this server's own (scheme http or https, host and port
// those of the Host header; "null" is never).
std::optional<ApiError> check_origin(std::string_view method, std::string_view origin,
                                     std::string_view fetch_site, std::string_view host_header);

}  // namespace tessera::server
