// Local model files for the page: what an OBJ and its MTL files name, a scene that frames the
// model (the quick look of client/src/quick_look.cpp), and the files a scene needs, gathered
// from the files a person picked, for the multipart body of docs/http-api.md "Files". Pure (no
// DOM): a picked file is anything with `name` and `text()`, as a File is; tests/e2e runs it
// under Node.

// ---- Paths, as the renderer reads them (renderer/src/scene/relative_path.cpp) ----

function parts(path, backslash) {
    return path.split(backslash ? /[/\\]/ : /\//).filter((p) => p !== "" && p !== ".");
}

function absolute(path) {
    return /^[/\\]/.test(path) || /^[A-Za-z]:/.test(path);
}

// The folder of a scene path with its trailing "/" ("" at the top).
export function folderOf(path) {
    const slash = path.lastIndexOf("/");
    return slash < 0 ? "" : path.slice(0, slash + 1);
}

// The last part of a path, "/" or "\" before it.
export function baseName(path) {
    return path.slice(Math.max(path.lastIndexOf("/"), path.lastIndexOf("\\")) + 1);
}

// A scene path as the scene's reader asks for it: "./" parts and doubled slashes dropped.
export function scenePath(path) {
    return parts(path, false).join("/");
}

// A reference made from inside a file in `folder` (an OBJ's mtllib, an MTL's map_Kd) as a path
// relative to the scene, or null where the renderer does not read it (absolute, or climbing
// out of the scene's folder). "\" counts as "/", as exporters write it.
export function resolveReference(folder, reference) {
    if (!reference || absolute(reference) || reference.includes("\0")) return null;
    const out = parts(folder, false);
    for (const part of parts(reference, true)) {
        if (part !== "..") out.push(part);
        else if (out.length === 0) return null;
        else out.pop();
    }
    return out.length ? out.join("/") : null;
}

// ---- What an OBJ and an MTL name ----

// The statements of a text, comments dropped: [keyword, rest of the line].
function* statements(text) {
    for (const raw of text.split(/\r\n|\r|\n/)) {
        const hash = raw.indexOf("#");
        const line = (hash < 0 ? raw : raw.slice(0, hash)).trim();
        if (!line) continue;
        const m = /^(\S+)\s*(.*)$/.exec(line);
        yield [m[1], m[2]];
    }
}

// An OBJ's `mtllib` names (several may share a line, as the renderer reads them) and the box
// of its `v` lines, null when it has none.
export function readObj(text) {
    const mtllibs = [];
    let min = null;
    let max = null;
    let vertices = 0;
    for (const [keyword, rest] of statements(text)) {
        if (keyword === "v") {
            const p = rest.split(/\s+/).slice(0, 3).map(Number);
            if (p.length < 3 || !p.every(Number.isFinite)) continue;  // the renderer names it
            vertices++;
            if (!min) {
                min = [...p];
                max = [...p];
            }
            for (let k = 0; k < 3; k++) {
                min[k] = Math.min(min[k], p[k]);
                max[k] = Math.max(max[k], p[k]);
            }
        } else if (keyword === "mtllib") {
            for (const name of rest.split(/\s+/)) {
                if (name && !mtllibs.includes(name)) mtllibs.push(name);
            }
        }
    }
    return {mtllibs, vertices, bounds: min && {min, max}};
}

// The images an MTL's `map_Kd` statements name (the only map the renderer applies), their
// options (-s 1 1 1, -clamp on, ...) skipped as renderer/src/scene/mtl_reader.cpp skips them.
export function readMtl(text) {
    const maps = [];
    for (const [keyword, rest] of statements(text)) {
        if (keyword !== "map_Kd") continue;
        const words = rest.split(/(\s+)/);  // words and the spaces between, to keep a name's
        let i = 0;
        const word = () => words[i];
        const skip = () => (i += 2);
        while (i < words.length && word().startsWith("-")) {
            const option = word();
            skip();
            if (["-o", "-s", "-t", "-mm"].includes(option)) {
                const isNumber = () => i < words.length && word() !== "" && Number.isFinite(Number(word()));
                for (let k = 0; k < 3 && isNumber(); k++) skip();
            } else {
                skip();
            }
        }
        const file = words.slice(i).join("").trim();
        if (file && !maps.includes(file)) maps.push(file);
    }
    return maps;
}

// ---- The framed scene: a port of client/src/quick_look.cpp ----

// Six significant digits, as quick_look.cpp's tidy(); no -0.
function tidy(v) {
    const out = Number(v.toPrecision(6));
    return out === 0 ? 0 : out;
}

// A round checker size near `length`: 1, 2 or 5 times a power of ten.
function roundSize(length) {
    const decade = 10 ** Math.floor(Math.log10(length));
    const m = length / decade;
    return tidy((m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * decade);
}

// The scene that frames a model of box `bounds` ({min, max}: [x, y, z]), naming it by `file`.
// client/src/quick_look.cpp (framed_scene_json) is the source of truth: the CLI's
// `tessera scene model.obj` writes the same scene, and a change there belongs here too
// (tests/e2e/model-files.test.js compares the two). The box here is of the OBJ's `v` lines;
// the CLI's is of the corners its triangles use, the same unless a vertex is unused.
export function framedScene(bounds, file) {
    const {min, max} = bounds;
    const centre = [0, 1, 2].map((k) => (min[k] + max[k]) / 2);
    const size = [0, 1, 2].map((k) => max[k] - min[k]);
    let radius = Math.hypot(...size) / 2;
    if (!(radius > 0) || !Number.isFinite(radius)) radius = 1;  // a point, or one flat triangle
    // 35 degrees round from +z toward +x, 25 up: (cos 25 sin 35, sin 25, cos 25 cos 35).
    const view = [0.519837, 0.422618, 0.742404];
    // The bounding sphere seen under a 40 degree field would need r / sin 20; a box fills less
    // of its sphere, so a little nearer.
    const distance = (1.05 * radius) / 0.34202;
    const eye = centre.map((c, k) => tidy(c + view[k] * distance));
    // The key light: high on the camera's left, four radii out.
    const key = centre.map((c, k) => tidy(c + [-0.75, 0.85, 0.3][k] * 4 * radius));
    const scene = {
        image: {width: 800, height: 600},
        camera: {position: eye, look_at: centre.map(tidy), up: [0, 1, 0], fov: 40},
        render: {samples: 4, background: [0.32, 0.36, 0.42]},
        ambient: [0.12, 0.12, 0.12],
        materials: {
            floor: {
                color: [0.75, 0.75, 0.75],
                pattern: {type: "checker", color: [0.55, 0.55, 0.55], size: roundSize(radius / 2)},
            },
        },
        lights: [{type: "point", position: key, intensity: 0.9}],
        objects: [
            {type: "plane", point: [tidy(centre[0]), tidy(min[1]), tidy(centre[2])], normal: [0, 1, 0],
             material: "floor"},
            {type: "mesh", file},
        ],
    };
    // Two spaces, each array of numbers on one line, as quick_look.cpp writes it.
    const oneLine = (a) => a.replace(/\s+/g, " ").replace("[ ", "[").replace(" ]", "]");
    return JSON.stringify(scene, null, 2).replace(/\[[-0-9.e+,\s]*\]/g, oneLine) + "\n";
}

// ---- The files a scene needs, from those picked ----

// The files a scene (its parsed JSON value) names itself: meshes' "file", materials' and
// objects' own materials' "texture"; each {path, pointer}. Inline OBJ texts ("obj") too, as
// {text, pointer}: their mtllib lie in the scene's folder.
export function sceneReferences(scene) {
    const out = [];
    if (!scene || typeof scene !== "object") return out;
    const esc = (k) => String(k).replace(/~/g, "~0").replace(/\//g, "~1");
    const material = (m, pointer) => {
        if (m && typeof m === "object" && typeof m.texture === "string") {
            out.push({path: m.texture, pointer: `${pointer}/texture`});
        }
    };
    if (scene.materials && typeof scene.materials === "object") {
        for (const [name, m] of Object.entries(scene.materials)) material(m, `/materials/${esc(name)}`);
    }
    if (Array.isArray(scene.objects)) {
        scene.objects.forEach((o, i) => {
            if (!o || typeof o !== "object") return;
            if (o.type === "mesh" && typeof o.file === "string") out.push({path: o.file, pointer: `/objects/${i}/file`});
            if (o.type === "mesh" && typeof o.obj === "string") out.push({text: o.obj, pointer: `/objects/${i}/obj`});
            material(o.material, `/objects/${i}/material`);
        });
    }
    return out;
}

// The picked files by name, one folder: every reference is looked up by its last part, so that
// "textures/wood.png" finds a picked "wood.png" (a file picker gives names, not folders).
// Exact first, then in any case (exporters on Windows write "Wood.PNG" for "wood.png").
export function pickedByName(files) {
    const byName = new Map();
    for (const f of files) if (!byName.has(f.name)) byName.set(f.name, f);
    const lower = new Map();
    for (const [name, f] of byName) if (!lower.has(name.toLowerCase())) lower.set(name.toLowerCase(), f);
    return {
        size: byName.size,
        names: () => [...byName.keys()],
        find(path) {
            const base = baseName(path);
            return byName.get(base) || lower.get(base.toLowerCase()) || null;
        },
    };
}

const isObj = (path) => /\.obj$/i.test(path);

// What each picked OBJ names, read once (a File's bytes never change; a model may be large).
const objCache = new WeakMap();
async function objOf(file) {
    if (!objCache.has(file)) objCache.set(file, readObj(await file.text()));
    return objCache.get(file);
}

// The parts to send for `scene` (its parsed value) from `picked` (pickedByName): each file the
// scene names, the mtllib files of its OBJs and the map_Kd images of those, named by their path
// relative to the scene as the renderer resolves it. Resolves to {parts: [[name, file]] in the
// order found, missing: [{path, by}] (what names a file that was not picked: a JSON Pointer or
// a file's path), outside: [{reference, by}] (references the renderer will not read), unused:
// [names] (picked files nothing names)}.
export async function gatherParts(scene, picked) {
    const parts = new Map();  // name -> file
    const used = new Set();
    const missing = [];
    const outside = [];
    const take = (path, by) => {
        if (parts.has(path)) return parts.get(path);
        const file = picked.find(path);
        if (!file) {
            if (!missing.some((m) => m.path === path)) missing.push({path, by});
            return null;
        }
        parts.set(path, file);
        used.add(file.name);
        return file;
    };
    const mtlsOf = async (obj, folder, by) => {
        for (const lib of obj.mtllibs) {
            const path = resolveReference(folder, lib);
            if (path === null) {
                outside.push({reference: lib, by});
                continue;
            }
            if (parts.has(path)) continue;
            const mtl = take(path, by);
            if (!mtl) continue;
            for (const map of readMtl(await mtl.text())) {
                const image = resolveReference(folderOf(path), map);
                if (image === null) outside.push({reference: map, by: path});
                else take(image, path);
            }
        }
    };
    for (const ref of sceneReferences(scene)) {
        if (ref.text !== undefined) {
            await mtlsOf(readObj(ref.text), "", ref.pointer);
            continue;
        }
        const path = scenePath(ref.path);
        const seen = parts.has(path);
        const file = take(path, ref.pointer);
        if (file && !seen && isObj(path)) await mtlsOf(await objOf(file), folderOf(path), path);
    }
    const unused = picked.names().filter((n) => !used.has(n));
    return {parts: [...parts], missing, outside, unused};
}

// The model among the picked files: the first OBJ by name, and how many others were left.
export function chooseModel(files) {
    const objs = [...files].filter((f) => isObj(f.name))
        .sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
    return {model: objs[0] || null, others: objs.slice(1).map((f) => f.name)};
}

// The server's warnings of an answer, as sentences: the JSON body's "warnings" (strings, or
// {path, message} as Scene::warnings has them) and the X-Tessera-Warnings header (a JSON
// array, or text); a header value that is a bare count says only how many.
export function serverWarnings(header, body) {
    const out = [];
    const add = (w) => {
        if (typeof w === "string" && w) out.push(w);
        else if (w && typeof w === "object" && typeof w.message === "string") {
            out.push(w.path ? `${w.path}: ${w.message}` : w.message);
        }
    };
    if (body && Array.isArray(body.warnings)) body.warnings.forEach(add);
    if (header && out.length === 0) {
        let parsed = null;
        try {
            parsed = JSON.parse(header);
        } catch {
            parsed = null;
        }
        if (Array.isArray(parsed)) parsed.forEach(add);
        else if (typeof parsed === "number") {
            out.push(`the server reports ${parsed} warning${parsed === 1 ? "" : "s"}`);
        }
        else add(header);
    }
    return out;
}
