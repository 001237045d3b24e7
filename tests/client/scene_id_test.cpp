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

// Piece by piece, as a server hashes an upload while it arrives: the id of the whole, however
// the text is cut (FIPS 180-2's two-block vector, and cuts inside and across its blocks).
TEST(SceneId, HashedInPiecesIsTheIdOfTheWhole) {
    const std::string text = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    ASSERT_EQ(scene_id(text), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{55}}) {
        TextIdHasher hasher;
        hasher.add(std::string_view(text).substr(0, cut));
        hasher.add(std::string_view(text).substr(cut));
        EXPECT_EQ(hasher.id(), scene_id(text)) << "cut at " << cut;
    }
    TextIdHasher empty;
    EXPECT_EQ(empty.id(), scene_id(""));
}

}  // namespace
}  // namespace tessera::client
