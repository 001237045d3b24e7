#include "origin_check.h"

#include <algorithm>
#include <cctype>
#include <charconv>

#include "ascii_lower.h"

namespace tessera::server {

namespace {

// A Host header or an origin's authority split into its name and port ("" when none):
// "[::1]:8080" -> "[::1]", "8080".
struct Authority {
    std::string name;
    std::string port;
};

Authority split_authority(std::string_view text) {
    Authority a;
    const std::size_t colon = text.rfind(':');
    const std::size_t bracket = text.rfind(']');
    if (colon != std::string_view::npos && (bracket == std::string_view::npos || colon > bracket)) {
        a.name = ascii_lower(text.substr(0, colon));
        a.port = std::string(text.substr(colon + 1));
    } else {
        a.name = ascii_lower(text);
    }
    return a;
}

bool is_ipv4_loopback(std::string_view name) {
    // Four decimal parts, the first 127.
    int parts = 0;
    while (true) {
        unsigned value = 0;
        const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), value);
        if (ec != std::errc() || end == name.data() || value > 255) return false;
        if (parts == 0 && value != 127) return false;
        ++parts;
        name.remove_prefix(static_cast<std::size_t>(end - name.data()));
        if (name.empty()) return parts == 4;
        if (name.front() != '.' || parts == 4) return false;
        name.remove_prefix(1);
    }
}

bool names_loopback(std::string_view name) {
    return name == "localhost" || name == "[::1]" || is_ipv4_loopback(name);
}

ApiError cross_origin(std::string message) {
    ApiError e;
    e.status = 403;
    e.code = "cross_origin";
    e.message = std::move(message);
    return e;
}

}  // namespace

bool is_loopback_address(std::string_view host) {
    const std::string name = ascii_lower(host);
    return name == "localhost" || name == "::1" || name == "[::1]" || is_ipv4_loopback(name);
}

std::optional<ApiError> check_host(std::string_view host_header,
                                   const std::vector<std::string>& allowed) {
    if (host_header.empty()) return std::nullopt;
    const Authority host = split_authority(host_header);
    if (names_loopback(host.name)) return std::nullopt;
    for (const std::string& name : allowed) {
        if (ascii_lower(name) == host.name) return std::nullopt;
    }
    ApiError e;
    e.status = 400;
    e.code = "bad_host";
    // The name is not quoted back: it is the attacker's, and it says nothing to the user.
    e.message =
        "this server listens on the loopback and answers only Host names of the loopback "
        "(localhost, 127.0.0.1, [::1]); start it with --allowed-host NAME to answer another";
    return e;
}

std::optional<ApiError> check_origin(std::string_view method, std::string_view origin,
                                     std::string_view fetch_site, std::string_view host_header) {
    if (method != "POST" && method != "PUT" && method != "DELETE" && method != "PATCH")
        return std::nullopt;
    const std::string site = ascii_lower(fetch_site);
    if (site == "cross-site" || site == "same-site") {
        return cross_origin("Sec-Fetch-Site: " + site +
                            ": a page of another origin may not change anything here");
    }
    if (origin.empty()) return std::nullopt;
    const std::string refused =
        "Origin is not this server's own: a page of another origin may "
        "not change anything here";
    std::string_view rest = origin;
    std::string default_port;
    if (rest.starts_with("http://")) {
        rest.remove_prefix(7);
        default_port = "80";
    } else if (rest.starts_with("https://")) {
        rest.remove_prefix(8);
        default_port = "443";
    } else {
        return cross_origin(refused);  // "null", or no origin a page of this server has
    }
    Authority from = split_authority(rest);
    Authority to = split_authority(host_header);
    // Ports are compared as the origin's scheme gives them: behind a TLS proxy the Host says
    // "example.org" and the Origin "https://example.org".
    if (from.port.empty()) from.port = default_port;
    if (to.port.empty()) to.port = default_port;
    if (host_header.empty() || from.name != to.name || from.port != to.port)
        return cross_origin(refused);
    return std::nullopt;
}

}  // namespace tessera::server
