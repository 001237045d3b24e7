// The defaults of the scene format (docs/scene-format.md) as JSON text, so that a reader of the
// format (the web page) takes them from the library instead of keeping its own copy.
#pragma once

#include <string>

namespace tessera {

// A JSON object, keys in the format's order: "scene" holds what a scene that leaves out image,
// camera, render, ambient, materials or lights gets, with render.adaptive's members as they are
// when it is given; "material", "lights" ({"point", "rect"}) and "objects" ({"plane", "mesh"})
// hold the members each takes when left out; "off_when_absent" lists the JSON Pointers (into
// this object) of blocks that are off unless given. Every value comes from the scene model's
// field initialisers (tessera/scene.h).
std::string scene_defaults_json();

}  // namespace tessera
