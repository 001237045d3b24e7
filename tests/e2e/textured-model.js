// A small textured model for the tests of model files, made here rather than kept as binary
// fixtures: a cube whose every face maps one PNG, its MTL in a folder of its own, the PNG in
// another, named as exporters name them (a backslash, a "..").
import fs from "node:fs";
import path from "node:path";
import zlib from "node:zlib";

// The texture's colour, sRGB bytes: green, far from the grey of an untextured white material.
export const kTextureRgb = [40, 190, 70];

function crc32(bytes) {
    let c = ~0;
    for (const b of bytes) {
        c ^= b;
        for (let k = 0; k < 8; k++) c = (c >>> 1) ^ (0xedb88320 & -(c & 1));
    }
    return ~c >>> 0;
}

// An 8-bit RGB PNG of w x h pixels, each rgb(x, y).
export function png(w, h, rgb) {
    const rows = [];
    for (let y = 0; y < h; y++) {
        rows.push(0);
        for (let x = 0; x < w; x++) rows.push(...rgb(x, y));
    }
    const chunk = (type, data) => {
        const head = Buffer.alloc(4);
        head.writeUInt32BE(data.length);
        const body = Buffer.concat([Buffer.from(type, "latin1"), data]);
        const crc = Buffer.alloc(4);
        crc.writeUInt32BE(crc32(body));
        return Buffer.concat([head, body, crc]);
    };
    const ihdr = Buffer.alloc(13);
    ihdr.writeUInt32BE(w, 0);
    ihdr.writeUInt32BE(h, 4);
    ihdr.set([8, 2, 0, 0, 0], 8);
    return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk("IHDR", ihdr),
                          chunk("IDAT", zlib.deflateSync(Buffer.from(rows))), chunk("IEND", Buffer.alloc(0))]);
}

// A cube from (-1, 0, -1) to (1, 2, 1), each face's corners at the texture's corners.
function cubeObj() {
    const v = [];
    for (const x of [-1, 1]) for (const y of [0, 2]) for (const z of [-1, 1]) v.push(`v ${x} ${y} ${z}`);
    // Corner index (1-based) of (x, y, z) in {0, 1}: x * 4 + y * 2 + z + 1.
    const at = (x, y, z) => x * 4 + y * 2 + z + 1;
    const faces = [
        [at(0, 0, 1), at(1, 0, 1), at(1, 1, 1), at(0, 1, 1)],  // +z
        [at(1, 0, 0), at(0, 0, 0), at(0, 1, 0), at(1, 1, 0)],  // -z
        [at(1, 0, 1), at(1, 0, 0), at(1, 1, 0), at(1, 1, 1)],  // +x
        [at(0, 0, 0), at(0, 0, 1), at(0, 1, 1), at(0, 1, 0)],  // -x
        [at(0, 1, 1), at(1, 1, 1), at(1, 1, 0), at(0, 1, 0)],  // +y
        [at(0, 0, 0), at(1, 0, 0), at(1, 0, 1), at(0, 0, 1)],  // -y
    ];
    return ["# a textured cube for the tests of model files", "mtllib materials/cube.mtl", ...v,
            "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "o cube", "usemtl painted",
            ...faces.map((f) => "f " + f.map((i, k) => `${i}/${k + 1}`).join(" ")), ""].join("\n");
}

// The model's files by their path relative to the OBJ's folder.
export function texturedModel() {
    return {
        "cube.obj": Buffer.from(cubeObj()),
        "materials/cube.mtl": Buffer.from("newmtl painted\nKd 1 1 1\nKs 0\nmap_Kd -s 1 1 1 ..\\textures\\green.png\n"),
        "textures/green.png": png(8, 8, () => kTextureRgb),
    };
}

// Writes the model's files under `dir`, returns their paths by relative path.
export function writeTexturedModel(dir) {
    const out = {};
    for (const [name, bytes] of Object.entries(texturedModel())) {
        const file = path.join(dir, ...name.split("/"));
        fs.mkdirSync(path.dirname(file), {recursive: true});
        fs.writeFileSync(file, bytes);
        out[name] = file;
    }
    return out;
}
