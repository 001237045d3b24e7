// The page's model-files module (server/web/model-files.js) on its own, under Node: what an OBJ
// and an MTL name, paths resolved as the renderer resolves them, the files a scene needs found
// among those picked, the server's warnings read, and the framed scene equal to the CLI's
// (`tessera scene model.obj`, client/src/quick_look.cpp: the source of truth).
import assert from "node:assert/strict";
import {execFileSync} from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import {test} from "node:test";
import {fileURLToPath} from "node:url";
import {
    baseName, chooseModel, folderOf, framedScene, gatherParts, pickedByName, readMtl, readObj,
    resolveReference, sceneReferences, serverWarnings,
} from "../../server/web/model-files.js";
import {texturedModel, writeTexturedModel} from "./textured-model.js";

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, "../..");
// The CLI beside the server ctest names (build/X/server/tessera-server -> build/X/client/tessera).
const serverBin = process.env.TESSERA_SERVER || path.join(repo, "build/release/server/tessera-server");
const cliBin = process.env.TESSERA_CLI || path.join(path.dirname(path.dirname(serverBin)), "client", "tessera");

// A picked file as the page has it: a name (no folder) and its text.
const fakeFile = (name, bytes) => ({name, size: bytes.length, text: async () => Buffer.from(bytes).toString("utf8")});
const flat = (files) => Object.entries(files).map(([name, bytes]) => fakeFile(baseName(name), bytes));

test("paths resolve as the renderer resolves them", () => {
    assert.equal(resolveReference("", "a.mtl"), "a.mtl");
    assert.equal(resolveReference("models/", "a.mtl"), "models/a.mtl");
    assert.equal(resolveReference("models/", "..\\textures\\wood.png"), "textures/wood.png");
    assert.equal(resolveReference("models/", ".\\SpiderTex.jpg"), "models/SpiderTex.jpg");
    assert.equal(resolveReference("models/", "../../x.png"), null, "out of the scene's folder");
    assert.equal(resolveReference("", "/home/artist/x.png"), null);
    assert.equal(resolveReference("", "C:\\x.png"), null);
    assert.equal(resolveReference("", ""), null);
    assert.equal(folderOf("a/b/c.obj"), "a/b/");
    assert.equal(folderOf("c.obj"), "");
    assert.equal(baseName("a\\b/c.png"), "c.png");
});

test("an OBJ's mtllib and box, an MTL's map_Kd with its options skipped", () => {
    const obj = readObj("# box\nmtllib a.mtl b.mtl\nmtllib a.mtl\nv 1 2 3\nv -1 5 0.5 # c\n" +
                        "vn 9 9 9\nvt 7 7\nv\t0 -4 2\r\nf 1 2 3\n");
    assert.deepEqual(obj.mtllibs, ["a.mtl", "b.mtl"]);
    assert.equal(obj.vertices, 3);
    assert.deepEqual(obj.bounds, {min: [-1, -4, 0.5], max: [1, 5, 3]});
    assert.equal(readObj("f 1 2 3\n").bounds, null);
    assert.deepEqual(readMtl("newmtl a\nmap_Kd -s 1 1 1 -o 0.5 -clamp on my wood.png\nmap_Ks spec.png\n" +
                             "newmtl b\nmap_Kd -bm 2 ..\\t\\x.jpg\nmap_Kd my wood.png\n"),
                     ["my wood.png", "..\\t\\x.jpg"]);
    // -s takes up to three numbers: a name after one number is the name.
    assert.deepEqual(readMtl("map_Kd -s 2 x.png"), ["x.png"]);
});

test("the files a scene needs are found among those picked, by name, in one folder", async () => {
    const model = texturedModel();
    const scene = JSON.parse(framedScene(readObj(model["cube.obj"].toString()).bounds, "cube.obj"));
    const all = flat(model);
    let found = await gatherParts(scene, pickedByName(all));
    // Named by the paths the OBJ and the MTL use, whatever the picked files' names.
    assert.deepEqual(found.parts.map(([name, f]) => [name, f.name]),
                     [["cube.obj", "cube.obj"], ["materials/cube.mtl", "cube.mtl"],
                      ["textures/green.png", "green.png"]]);
    assert.deepEqual([found.missing, found.outside, found.unused], [[], [], []]);

    // The texture not picked: named with what names it; an extra file: unused.
    found = await gatherParts(scene, pickedByName([...all.slice(0, 2), fakeFile("notes.txt", "x")]));
    assert.deepEqual(found.missing, [{path: "textures/green.png", by: "materials/cube.mtl"}]);
    assert.deepEqual(found.unused, ["notes.txt"]);
    assert.equal(found.parts.length, 2);

    // Case differs (an exporter on Windows): still found.
    found = await gatherParts(scene, pickedByName([all[0], all[1], fakeFile("GREEN.PNG", "png")]));
    assert.deepEqual(found.missing, []);
    assert.equal(found.parts[2][1].name, "GREEN.PNG");

    // Nothing picked: the scene's own file is missing, at its pointer.
    found = await gatherParts(scene, pickedByName([]));
    assert.deepEqual(found.missing, [{path: "cube.obj", by: "/objects/1/file"}]);

    // Textures of materials, inline OBJ texts' mtllib, references out of the folder.
    const other = {
        materials: {"a/b": {texture: "./img//t.png"}},
        objects: [{type: "mesh", obj: "mtllib ../up.mtl\nmtllib m.mtl\nv 0 0 0\n"},
                  {type: "sphere", material: {texture: "s.jpg"}}],
    };
    assert.deepEqual(sceneReferences(other).map((r) => r.pointer),
                     ["/materials/a~1b/texture", "/objects/0/obj", "/objects/1/material/texture"]);
    found = await gatherParts(other, pickedByName([fakeFile("t.png", "1"), fakeFile("m.mtl", "map_Kd s.jpg\n"),
                                                   fakeFile("s.jpg", "2")]));
    assert.deepEqual(found.parts.map(([n]) => n), ["img/t.png", "m.mtl", "s.jpg"]);
    assert.deepEqual(found.outside, [{reference: "../up.mtl", by: "/objects/0/obj"}]);
    const chosen = chooseModel([fakeFile("b.OBJ", ""), fakeFile("a.obj", ""), fakeFile("a.mtl", "")]);
    assert.deepEqual([chosen.model.name, chosen.others], ["a.obj", ["b.OBJ"]]);
    assert.equal(chooseModel([fakeFile("a.mtl", "")]).model, null);
});

test("the server's warnings, from the JSON or the header", () => {
    assert.deepEqual(serverWarnings(null, {warnings: ["a", {path: "/objects/0", message: "b"}, {message: "c"}]}),
                     ["a", "/objects/0: b", "c"]);
    assert.deepEqual(serverWarnings('["x","y"]', {}), ["x", "y"]);
    assert.deepEqual(serverWarnings("2", null), ["the server reports 2 warnings"]);
    assert.deepEqual(serverWarnings("plain words", null), ["plain words"]);
    assert.deepEqual(serverWarnings(null, {state: "done"}), []);
});

// Every number of `got` within 1e-5 (relative) of `want`'s, the rest equal.
function assertClose(got, want, where = "") {
    if (typeof want === "number") {
        assert.equal(typeof got, "number", where);
        assert.ok(Math.abs(got - want) <= 1e-5 * Math.max(1, Math.abs(want)), `${where}: ${got} vs ${want}`);
    } else if (want && typeof want === "object") {
        assert.deepEqual(Object.keys(got), Object.keys(want), where);
        for (const k of Object.keys(want)) assertClose(got[k], want[k], `${where}/${k}`);
    } else {
        assert.equal(got, want, where);
    }
}

test("the framed scene is the CLI's quick look (tessera scene model.obj)", (t) => {
    if (!fs.existsSync(cliBin)) {
        t.skip(`no CLI at ${cliBin}`);
        return;
    }
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), "tessera-e2e-model-"));
    try {
        const cube = writeTexturedModel(dir)["cube.obj"];
        // And a model off the origin, of other proportions, with negative coordinates.
        const flatModel = path.join(dir, "plate.obj");
        fs.writeFileSync(flatModel, "v -130.5 7 2\nv 20 7.25 2\nv 20 40 -310\nv -130.5 40 -310\nf 1 2 3 4\n");
        for (const file of [cube, flatModel]) {
            const cli = JSON.parse(execFileSync(cliBin, ["scene", path.basename(file)], {cwd: dir, encoding: "utf8"}));
            const name = cli.objects[1].file;
            const ours = JSON.parse(framedScene(readObj(fs.readFileSync(file, "utf8")).bounds, name));
            assertClose(ours, cli, path.basename(file));
        }
        // Written as a person writes it: two spaces, arrays of numbers on one line.
        const text = framedScene({min: [0, 0, 0], max: [1, 1, 1]}, "m.obj");
        assert.match(text, /\n {4}"position": \[[-\d.]+, [-\d.]+, [-\d.]+\],\n/);
    } finally {
        fs.rmSync(dir, {recursive: true, force: true});
    }
});
