#include "tessera/version.h"

#include <string>

#include <build_id.h>  // generated in the build folder (renderer/build_id.cmake)

namespace tessera {

namespace {
#define TESSERA_STRING(x) #x
#define TESSERA_EXPAND(x) TESSERA_STRING(x)
#if defined(__clang__)
constexpr std::string_view kCompiler = "clang " __clang_version__;
#elif defined(__GNUC__)
constexpr std::string_view kCompiler = "gcc " TESSERA_EXPAND(__GNUC__) "." TESSERA_EXPAND(
    __GNUC_MINOR__) "." TESSERA_EXPAND(__GNUC_PATCHLEVEL__);
#else
constexpr std::string_view kCompiler = "unknown compiler";
#endif
constexpr std::string_view kBuild = "renderer " TESSERA_SOURCE_ID ", ";
}  // namespace

std::string_view version() {
    return TESSERA_VERSION;
}

std::string_view build() {
    static const std::string text = std::string(kBuild) + std::string(kCompiler);
    return text;
}

}  // namespace tessera
