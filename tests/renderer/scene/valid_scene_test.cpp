// A scene is validated once on its way to a World: the parsers hand out the proof
// (ValidScene) that World trusts, and a plain Scene, however made, is checked by World.
#include <gtest/gtest.h>

#include <string>

#include "tessera/error.h"
#include "tessera/nff.h"
#include "tessera/scene_json.h"
#include "tessera/validate.h"
#include "tessera/world.h"

namespace tessera {
namespace {

constexpr const char* kScene =
    R"({"objects": [{"type": "sphere", "center": [0, 0, -3], "radius": 1}],
                                   "lights": [{"type": "point", "position": [0, 5, 0]}]})";
constexpr const char* kBroken =
    R"({"objects": [{"type": "sphere", "center": [0, 0, -3], "radius": -1}]})";

// A default-made ValidScene (what a server's request holds once its scene is freed) must be
// one that validate() passes.
TEST(ValidScene, TheDefaultSceneIsValid) {
    EXPECT_FALSE(validate(ValidScene().scene()));
    EXPECT_FALSE(validate(Scene{}));
}

TEST(ValidScene, ParsersGiveTheSameErrorsWithOrWithoutTheProof) {
    const auto plain = parse_scene(kBroken);
    const auto valid = parse_valid_scene(kBroken);
    ASSERT_FALSE(plain);
    ASSERT_FALSE(valid);
    EXPECT_EQ(valid.error().path, "/objects/0/radius");
    EXPECT_EQ(valid.error().message, plain.error().message);

    const std::string nff =
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\n"
        "resolution 8 8\ns 0 0 0 -1\n";
    const auto nff_plain = parse_nff(nff);
    const auto nff_valid = parse_valid_scene_text(nff, "x.nff");
    ASSERT_FALSE(nff_plain);
    ASSERT_FALSE(nff_valid);
    EXPECT_EQ(nff_valid.error().line, nff_plain.error().line);
    EXPECT_EQ(nff_valid.error().message, nff_plain.error().message);
}

TEST(ValidScene, ValidatedLeavesABrokenSceneInPlace) {
    Scene scene = *parse_scene(kScene);
    scene.image.width = 0;
    const auto valid = validated(std::move(scene));
    ASSERT_FALSE(valid);
    EXPECT_EQ(valid.error().path, "/image/width");
    EXPECT_EQ(scene.objects.size(), 1u);  // not moved from
}

TEST(ValidScene, WorldTrustsTheProofAndChecksAPlainScene) {
    const auto valid = parse_valid_scene(kScene);
    ASSERT_TRUE(valid);
    const World trusted(*valid, 1);
    const World checked(valid->scene(), 1);
    EXPECT_EQ(trusted.info().primitives, checked.info().primitives);
    EXPECT_EQ(trusted.info().bvh_nodes, checked.info().bvh_nodes);

    // The scene taken back out of its proof and broken is refused, as any plain Scene.
    Scene edited = parse_valid_scene(kScene).value().release();
    edited.image.width = -1;
    try {
        const World world(edited, 1);
        FAIL() << "a broken scene built a World";
    } catch (const SceneException& e) {
        EXPECT_EQ(e.error().path, "/image/width");
    }
}

}  // namespace
}  // namespace tessera
