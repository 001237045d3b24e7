// The page's JSON-with-places module (server/web/json-text.js) on its own, under Node: JSON
// Pointers to places in the text, the server's byte columns, edits that touch one value, and
// formatting that keeps every number's spelling.
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import {test} from "node:test";
import {fileURLToPath} from "node:url";
import {
    editAt, formatJson, lineColumnOf, locatePointer, offsetOfLineByteColumn, parseJson, pointerTokens,
    setKeyOrder, valueAt,
} from "../../server/web/json-text.js";

const here = path.dirname(fileURLToPath(import.meta.url));
const scenes = path.resolve(here, "../../scenes");

const apply = (text, edit) => (edit ? text.slice(0, edit.from) + edit.insert + text.slice(edit.to) : text);
const lineOf = (text, pointer) => lineColumnOf(text, locatePointer(parseJson(text), pointer).offset).line;

test("every value of every example scene is found by its pointer", () => {
    for (const file of fs.readdirSync(scenes).filter((f) => f.endsWith(".json"))) {
        const text = fs.readFileSync(path.join(scenes, file), "utf8");
        const parsed = parseJson(text);
        assert.equal(parsed.error, null, file);
        assert.deepEqual(valueAt(parsed, ""), JSON.parse(text), file);
        for (const [pointer, node] of parsed.byPointer) {
            let expected = JSON.parse(text);
            for (const t of pointerTokens(pointer)) expected = expected[t];
            assert.deepEqual(valueAt(parsed, pointer), expected, `${file} ${pointer}`);
            assert.equal(locatePointer(parsed, pointer).exact, true);
            assert.ok(node.end > node.start);
        }
    }
});

test("a pointer names the line of its key; a missing one the object that lacks it", () => {
    const text = '{\n  "objects": [\n    {\n      "type": "sphere",\n      "center": [0, 0, 0],\n' +
                 '      "radius": -1\n    }\n  ],\n  "materials": {"a/b~c": {"ior": 0}}\n}\n';
    assert.equal(lineOf(text, "/objects/0/radius"), 6);
    assert.equal(lineOf(text, "/objects/0/center/2"), 5);
    assert.equal(lineOf(text, "/objects/0/material"), 3);  // missing: the sphere's "{"
    assert.equal(lineOf(text, "/objects/7"), 2);           // past the end: the array's key
    assert.equal(lineOf(text, "/materials/a~1b~0c/ior"), 9);
    assert.equal(lineOf(text, ""), 1);
    assert.equal(locatePointer(parseJson(text), "/objects/0/material").exact, false);
});

test("a duplicate key's pointer is its second occurrence (the one refused)", () => {
    const text = '{\n  "objects": [],\n  "ambient": [0, 0, 0],\n  "objects": []\n}';
    assert.equal(lineOf(text, "/objects"), 4);
});

test("malformed text keeps the places before the fault", () => {
    const text = '{\n  "image": {"width": 64,\n  "objects": [}\n';
    const parsed = parseJson(text);
    assert.ok(parsed.error);
    assert.deepEqual(lineColumnOf(text, parsed.error.offset), {line: 3, column: 15});
    assert.equal(lineOf(text, "/image/width"), 2);
    for (const bad of ["", "   ", "{} x", "[1,]", '{"a" 1}', "{'a': 1}", '"\\x"', "01", "1.", "-", "nul",
                       '{"a": 1,}', "[1 2]", '"a\nb"']) {
        assert.ok(parseJson(bad).error, JSON.stringify(bad));
    }
    for (const good of ["0", "-0.5e-3", "[]", "{}", '"\\u00e9\\n"', "true", " null ", '{"a": [1, {"b": false}]}']) {
        assert.equal(parseJson(good).error, null, good);
    }
});

test("the server's byte columns become the editor's character columns", () => {
    assert.equal(offsetOfLineByteColumn('{"é": 1x}', 1, 9), 7);   // é is two bytes
    assert.equal(offsetOfLineByteColumn('{"€": 1x}', 1, 10), 7);  // € three
    assert.equal(offsetOfLineByteColumn('{"😀": 1x}', 1, 11), 8); // 😀 four bytes, two UTF-16 units
    assert.equal(offsetOfLineByteColumn("ab\ncd\n", 2, 2), 4);
    assert.equal(offsetOfLineByteColumn("ab\ncd", 2, 99), 5);     // clamped to the line
    assert.equal(offsetOfLineByteColumn("ab", 7, 1), 2);          // past the end: the end
});

test("formatting keeps every number as written and the repository's layout", () => {
    for (const file of fs.readdirSync(scenes).filter((f) => f.endsWith(".json"))) {
        const text = fs.readFileSync(path.join(scenes, file), "utf8");
        // The scenes of the repository are written in the very layout the page formats to.
        assert.equal(formatJson(text), text, file);
        // From one line (as /v1/examples serves them) to that layout.
        const oneLine = JSON.stringify(JSON.parse(text));
        assert.deepEqual(JSON.parse(formatJson(oneLine)), JSON.parse(oneLine), file);
        assert.equal(formatJson(oneLine).split("\n").length, text.split("\n").length, file);
    }
    assert.equal(formatJson('{"seed": 18446744073709551615, "x": [1.0, 2e3]}'),
                 '{\n  "seed": 18446744073709551615,\n  "x": [1.0, 2e3]\n}\n');
    assert.equal(formatJson("{"), null);
});

// The key order the page takes from GET /v1/scene-defaults ("scene"), in the shape it comes
// in; page.test.js checks the page against the server's own answer.
const kFormatOrder = {
    image: {width: 0, height: 0},
    camera: {},
    render: {max_depth: 0, samples: 0, sampler: "", adaptive: {threshold: 0, max_samples: 0},
             seed: 0, background: [], min_weight: 0, transfer: ""},
    ambient: [],
    materials: {},
    lights: [],
};

test("a new key goes last until the format's order is known, then at its place", () => {
    const text = '{"render": {"samples": 2, "seed": 1}, "objects": []}';
    setKeyOrder({});
    assert.equal(apply(text, editAt(text, "/render/max_depth", 3)),
                 '{"render": {"samples": 2, "seed": 1, "max_depth": 3}, "objects": []}');
    setKeyOrder(kFormatOrder);
    assert.equal(apply(text, editAt(text, "/render/max_depth", 3)),
                 '{"render": {"max_depth": 3, "samples": 2, "seed": 1}, "objects": []}');
    assert.equal(apply(text, editAt(text, "/render/adaptive/max_samples", 8)),
                 '{"render": {"samples": 2, "adaptive": {"max_samples": 8}, "seed": 1}, "objects": []}');
    assert.equal(apply(text, editAt(text, "/image/height", 8)),
                 '{"image": {"height": 8}, "render": {"samples": 2, "seed": 1}, "objects": []}');
});

test("an edit changes one value and leaves the rest of the text alone", () => {
    setKeyOrder(kFormatOrder);
    const text = fs.readFileSync(path.join(scenes, "soft-shadows.json"), "utf8");
    let out = apply(text, editAt(text, "/render/samples", 16));
    assert.equal(JSON.parse(out).render.samples, 16);
    assert.equal(out.split("\n").length, text.split("\n").length);
    assert.equal(out.replace('"samples": 16', '"samples": 4'), text);
    assert.equal(editAt(text, "/render/samples", 4), null);  // already so

    // A new key at its place in the format's order, indented like its neighbours.
    out = apply(text, editAt(text, "/render/sampler", "sobol"));
    assert.match(out, /\n {4}"samples": 4,\n {4}"sampler": "sobol",\n {4}"background"/);
    // A new object, and its removal back to the very text.
    const withAdaptive = apply(text, editAt(text, "/render/adaptive/threshold", 0.02));
    assert.deepEqual(JSON.parse(withAdaptive).render.adaptive, {threshold: 0.02});
    assert.equal(apply(withAdaptive, editAt(withAdaptive, "/render/adaptive", undefined)), text);
    // Removing the last member, the first, and the only one.
    const r = '{\n  "render": {\n    "samples": 4,\n    "seed": 2\n  }\n}\n';
    assert.equal(apply(r, editAt(r, "/render/seed", undefined)), '{\n  "render": {\n    "samples": 4\n  }\n}\n');
    assert.equal(apply(r, editAt(r, "/render/samples", undefined)), '{\n  "render": {\n    "seed": 2\n  }\n}\n');
    assert.equal(apply('{"render": {"seed": 2}, "objects": []}',
                       editAt('{"render": {"seed": 2}, "objects": []}', "/render/seed", undefined)),
                 '{"render": {}, "objects": []}');
});

test("edits of a scene written on one line stay on one line", () => {
    setKeyOrder(kFormatOrder);
    const text = '{"objects": []}';
    assert.equal(apply(text, editAt(text, "/image/width", 320)), '{"image": {"width": 320}, "objects": []}');
    const two = apply(text, editAt(text, "/render/samples", 2));
    assert.equal(apply(two, editAt(two, "/render/sampler", "sobol")),
                 '{"render": {"samples": 2, "sampler": "sobol"}, "objects": []}');
    assert.equal(apply("{}", editAt("{}", "/render/max_depth", 3)), '{"render": {"max_depth": 3}}');
    assert.throws(() => editAt("[1]", "/render/samples", 2));
    assert.throws(() => editAt("{", "/render/samples", 2));
    assert.throws(() => editAt('{"render": 5}', "/render/samples", 2));
});
