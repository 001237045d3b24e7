// Who may render (docs/http-api.md, "Tokens"): the bearer tokens of --token-file, kept only as
// SHA-256 digests, and the one check of a request's `Authorization: Bearer TOKEN` against them.
// A token is never logged or echoed; what names it in the access log and as a job's owner is
// its digest (a fingerprint of its first 8 hex digits in the log).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"

namespace tessera::server {

using Digest = std::array<std::uint8_t, 32>;  // SHA-256

Digest sha256(std::string_view text);
std::string hex(const Digest& digest);

// Who a request's token is: its digest in hex (a job's owner) and the first 8 of those digits
// (the access log's fingerprint).
struct TokenIdentity {
    std::string owner;
    std::string fingerprint;
};

class TokenSet {
  public:
    // The tokens of a file: one a line, surrounding whitespace trimmed, blank lines and lines
    // whose first non-blank character is '#' skipped. A file that cannot be read, or has no
    // token, is an error that names it.
    static Expected<TokenSet, std::string> load(const std::string& path);
    static TokenSet of(const std::vector<std::string>& tokens);

    // The identity of the token in an Authorization header's value ("Bearer TOKEN"); nothing
    // when there is none or it is not one of these. Every digest is compared, each in constant
    // time, so the time taken says nothing about which bytes matched.
    std::optional<TokenIdentity> check(std::string_view authorization) const;

    std::size_t size() const { return digests_.size(); }

  private:
    std::vector<Digest> digests_;
};

}  // namespace tessera::server
