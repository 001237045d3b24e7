#include "tessera/client/scene_id.h"

#include <openssl/evp.h>

#include <memory>
#include <stdexcept>

namespace tessera::client {

std::string scene_id(std::string_view text) {
    const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(),
                                                                      &EVP_MD_CTX_free);
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
        EVP_DigestUpdate(ctx.get(), text.data(), text.size()) != 1 ||
        EVP_DigestFinal_ex(ctx.get(), digest, &length) != 1) {
        throw std::runtime_error("SHA-256 failed (OpenSSL)");
    }
    static constexpr char kHex[] = "0123456789abcdef";
    std::string id;
    id.reserve(2 * length);
    for (unsigned int i = 0; i < length; ++i) {
        id += kHex[digest[i] >> 4];
        id += kHex[digest[i] & 15];
    }
    return id;
}

}  // namespace tessera::client
