#include "tessera/client/scene_id.h"

#include <gtest/gtest.h>

namespace tessera::client {
namespace {

// FIPS 180-2's test vectors.
TEST(SceneId, IsTheLowercaseHexSha256OfTheBytes) {
    EXPECT_EQ(scene_id(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(scene_id("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    // Every byte counts, a NUL too.
    EXPECT_NE(scene_id(std::string_view("a\0b", 3)), scene_id("ab"));
}

}  // namespace
}  // namespace tessera::client
