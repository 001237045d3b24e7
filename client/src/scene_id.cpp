#include "tessera/client/scene_id.h"

#include <openssl/evp.h>

#include <memory>
#include <stdexcept>

namespace tessera::client {
namespace {

class Sha256 {
  public:
    Sha256() : ctx_(EVP_MD_CTX_new(), &EVP_MD_CTX_free) {
        if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) fail();
    }

    void add(std::string_view bytes) {
        if (EVP_DigestUpdate(ctx_.get(), bytes.data(), bytes.size()) != 1) fail();
    }

    // "LEN:BYTES,": the length first, so that no two lists of strings hash the same bytes.
    void add_netstring(std::string_view bytes) {
        add(std::to_string(bytes.size()) + ":");
        add(bytes);
        add(",");
    }

    std::string hex() {
        unsigned char digest[EVP_MAX_MD_SIZE];
        unsigned int length = 0;
        if (EVP_DigestFinal_ex(ctx_.get(), digest, &length) != 1) fail();
        static constexpr char kHex[] = "0123456789abcdef";
        std::string id;
        id.reserve(2 * length);
        for (unsigned int i = 0; i < length; ++i) {
            id += kHex[digest[i] >> 4];
            id += kHex[digest[i] & 15];
        }
        return id;
    }

  private:
    [[noreturn]] static void fail() { throw std::runtime_error("SHA-256 failed (OpenSSL)"); }
    std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

}  // namespace

std::string scene_id(std::string_view text) {
    Sha256 sha;
    sha.add(text);
    return sha.hex();
}

struct TextIdHasher::Impl {
    Sha256 sha;
};

TextIdHasher::TextIdHasher() : impl_(std::make_unique<Impl>()) {}
TextIdHasher::~TextIdHasher() = default;

void TextIdHasher::add(std::string_view bytes) {
    impl_->sha.add(bytes);
}

std::string TextIdHasher::id() {
    return impl_->sha.hex();
}

std::string scene_id(std::string_view text, const SceneFileParts& files) {
    // A scene without files keeps the id of its text alone (PUT of the bare body).
    if (files.empty()) return scene_id(text);
    Sha256 sha;
    sha.add("tessera-scene-files/1\n");
    sha.add_netstring(text);
    for (const auto& [name, bytes] : files) {
        sha.add_netstring(name);
        sha.add_netstring(bytes);
    }
    return sha.hex();
}

}  // namespace tessera::client
