#include "tokens.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <cctype>
#include <fstream>

namespace tessera::server {

namespace {

std::string_view trimmed(std::string_view text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
        text.remove_prefix(1);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
        text.remove_suffix(1);
    return text;
}

}  // namespace

Digest sha256(std::string_view text) {
    Digest digest{};
    unsigned int size = 0;
    EVP_Digest(text.data(), text.size(), digest.data(), &size, EVP_sha256(), nullptr);
    return digest;
}

std::string hex(const Digest& digest) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    for (const std::uint8_t b : digest) {
        out += kHex[b >> 4];
        out += kHex[b & 15];
    }
    return out;
}

Expected<TokenSet, std::string> TokenSet::load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Unexpected{path + ": cannot be read"};
    std::vector<std::string> tokens;
    std::string line;
    while (std::getline(in, line)) {
        const std::string_view token = trimmed(line);
        if (token.empty() || token.front() == '#') continue;
        tokens.emplace_back(token);
    }
    if (in.bad()) return Unexpected{path + ": cannot be read"};
    if (tokens.empty()) return Unexpected{path + ": has no token (one per line, # comments)"};
    return of(tokens);
}

TokenSet TokenSet::of(const std::vector<std::string>& tokens) {
    TokenSet set;
    for (const std::string& token : tokens)
        set.digests_.push_back(sha256(token));
    return set;
}

std::optional<TokenIdentity> TokenSet::check(std::string_view authorization) const {
    // The scheme is case-insensitive (RFC 9110 11.1); the token is taken as it is.
    constexpr std::string_view kScheme = "bearer ";
    if (authorization.size() <= kScheme.size()) return std::nullopt;
    for (std::size_t i = 0; i < kScheme.size(); ++i) {
        if (std::tolower(static_cast<unsigned char>(authorization[i])) != kScheme[i])
            return std::nullopt;
    }
    const std::string_view token = trimmed(authorization.substr(kScheme.size()));
    if (token.empty()) return std::nullopt;
    // Digests have one length whatever the token's, and every one is compared: no early exit.
    const Digest presented = sha256(token);
    const Digest* found = nullptr;
    for (const Digest& digest : digests_) {
        const bool same = CRYPTO_memcmp(digest.data(), presented.data(), digest.size()) == 0;
        if (same) found = &digest;
    }
    if (!found) return std::nullopt;
    const std::string owner = hex(*found);
    return TokenIdentity{owner, owner.substr(0, 8)};
}

}  // namespace tessera::server
