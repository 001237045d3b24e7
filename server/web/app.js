// The Tessera web page: edit a scene, render it as a job, watch its tiles arrive, see the
// server's errors at their place in the text. Speaks only the HTTP API (docs/http-api.md),
// through apiFetch (api.js: the server's token, when it wants one).
import {apiFetch, withToken} from "./api.js";
import {Editor} from "./editor.js";
import {FetchEventSource, CLOSED} from "./event-stream.js";
import {
    editAt, formatJson, lineColumnOf, locatePointer, offsetOfLineByteColumn, parseJson, pointerTokens,
    setKeyOrder, valueAt,
} from "./json-text.js";
import {showCharts} from "./chart.js";
import {chooseModel, framedScene, gatherParts, pickedByName, readObj, serverWarnings} from "./model-files.js";

const $ = (id) => document.getElementById(id);
const kStore = "tessera.scene.v1";
const kImageEveryMs = 250;  // fetch the image so far at most this often while tiles arrive
const kPollEveryMs = 500;   // job status (state, elapsed time) while it runs

// ---- Small formatting helpers ----

function seconds(ms) {
    if (ms === undefined || ms === null) return "–";
    if (ms < 1000) return `${Math.round(ms)} ms`;
    if (ms < 60_000) return `${(ms / 1000).toFixed(ms < 10_000 ? 2 : 1)} s`;
    const m = Math.floor(ms / 60_000);
    return `${m} min ${Math.round((ms % 60_000) / 1000)} s`;
}

function count(n) {
    if (n === undefined || n === null || !Number.isFinite(n)) return "–";
    if (n >= 1e9) return `${(n / 1e9).toFixed(2)} G`;
    if (n >= 1e6) return `${(n / 1e6).toFixed(n >= 1e8 ? 0 : n >= 1e7 ? 1 : 2)} M`;
    if (n >= 1e4) return `${(n / 1e3).toFixed(0)} k`;
    return String(Math.round(n));
}

function bytes(n) {
    return n >= 1 << 20 ? `${(n / (1 << 20)).toFixed(1)} MiB` : `${Math.ceil(n / 1024)} kB`;
}

// ---- The format's defaults, from the server (GET /v1/scene-defaults) ----

let defaults = null;  // the server's answer; null until it came, or when it could not be had

// The default of the scene key at `pointer` (as "/render/samples"); undefined when unknown.
function defaultAt(pointer) {
    let v = defaults && defaults.scene;
    for (const t of pointerTokens(pointer)) v = v && typeof v === "object" ? v[t] : undefined;
    return v;
}

async function loadDefaults() {
    try {
        const res = await apiFetch("/v1/scene-defaults");
        const got = res.ok ? await res.json() : null;
        if (!got || typeof got.scene !== "object") throw new Error(`status ${res.status}`);
        defaults = got;
        setKeyOrder(defaults.scene);
    } catch (e) {
        notice(`The format's defaults could not be loaded (${e.message}); the controls show only ` +
               "what the scene says.", "warn");
    }
}

// ---- The editor and the scene text ----

const editor = new Editor($("editor"), {label: "Scene (JSON)", describedBy: "editor-keys scene-error"});
const examples = Object.create(null);  // name -> formatted text
let loadedFrom = "";  // the example whose text was loaded last

editor.on("cursor", (c) => {
    $("cursor-pos").textContent = `Ln ${c.line}, Col ${c.column}`;
});

let checkTimer = 0;
let saveTimer = 0;
editor.on("change", () => {
    clearTimeout(checkTimer);
    checkTimer = setTimeout(sceneChanged, 120);
    clearTimeout(saveTimer);
    saveTimer = setTimeout(saveScene, 400);
    hideSceneError();
});

function sceneChanged() {
    const parsed = parseJson(editor.text);
    const state = $("json-state");
    if (parsed.error) {
        const at = lineColumnOf(editor.text, parsed.error.offset);
        state.textContent = `not JSON yet: line ${at.line}, column ${at.column}: ${parsed.error.message}`;
        state.className = "json-state warn";
    } else {
        state.textContent = "valid JSON";
        state.className = "json-state ok";
    }
    readKnobs(parsed);
}

function saveScene() {
    try {
        localStorage.setItem(kStore, JSON.stringify({example: $("example").value, text: editor.text}));
    } catch {
        // Storage may be off (private windows); the scene then lives as long as the page.
    }
}

async function loadExamples() {
    const picker = $("example");
    let saved = null;
    try {
        saved = JSON.parse(localStorage.getItem(kStore) || "null");
    } catch {
        saved = null;
    }
    try {
        const res = await apiFetch("/v1/examples");
        const text = await res.text();
        const parsed = parseJson(text);
        if (!res.ok || !parsed.root || parsed.root.type !== "object") throw new Error(`status ${res.status}`);
        // Each example formatted from its own text, so its numbers keep their spelling.
        for (const m of parsed.root.members) {
            examples[m.key] = formatJson(text.slice(m.value.start, m.value.end));
        }
    } catch (e) {
        notice(`The examples could not be loaded (${e.message}); write a scene by hand.`, "warn");
    }
    const names = Object.keys(examples);
    picker.replaceChildren();
    for (const name of names) picker.append(new Option(name, name));
    if (names.length === 0) picker.append(new Option("(none)", ""));
    if (saved && typeof saved.text === "string" && saved.text.trim()) {
        picker.value = names.includes(saved.example) ? saved.example : names[0] || "";
        loadedFrom = picker.value;
        editor.setText(saved.text);
        if (saved.text !== examples[picker.value]) {
            notice("Your last scene is back, as you left it. Pick an example to start afresh.");
        }
    } else {
        const first = names.includes("whitted") ? "whitted" : names[0];
        if (first) {
            picker.value = first;
            loadedFrom = first;
            editor.setText(examples[first]);
        } else {
            editor.setText('{\n  "objects": []\n}\n');
        }
    }
    sceneChanged();
}

$("example").addEventListener("change", () => {
    const name = $("example").value;
    if (!(name in examples)) return;
    const edited = editor.text !== examples[loadedFrom];
    loadedFrom = name;
    editor.setText(examples[name]);
    sceneChanged();
    saveScene();
    if (edited) notice(`Loaded “${name}”. Ctrl+Z in the editor brings your edited text back.`);
});

$("format").addEventListener("click", () => {
    const formatted = formatJson(editor.text);
    if (formatted === null) {
        const parsed = parseJson(editor.text);
        const at = lineColumnOf(editor.text, parsed.error.offset);
        showSceneError(`cannot format: ${parsed.error.message}`, at.line, parsed.error.offset, "",
                       at.column);
        return;
    }
    if (formatted === editor.text) return;
    const line = editor.cursor().line;
    editor.setText(formatted);
    const lines = formatted.split("\n");
    const offset = lines.slice(0, Math.min(line, lines.length) - 1).join("\n").length + (line > 1 ? 1 : 0);
    editor.setCursor(Math.min(offset, formatted.length));
});

// ---- Model files: an OBJ with its MTL files and textures, picked or dropped ----

// The files picked so far, by name in one folder (model-files.js); they go with every render
// whose scene names them, as the parts of a multipart body (docs/http-api.md "Files"). Files
// cannot be kept over a reload: a scene saved with files names them, and the page says so.
let pickedFiles = [];
let picked = pickedByName([]);

const kFilesHint = $("files-text").textContent;

function showFilesBar() {
    $("files-clear").hidden = pickedFiles.length === 0;
    const total = pickedFiles.reduce((n, f) => n + f.size, 0);
    $("files-text").textContent = pickedFiles.length === 0 ? kFilesHint
        : `Sent where the scene names them (${bytes(total)}): ${pickedFiles.map((f) => f.name).join(", ")}`;
}

// The page's own warnings about files (before the server's), as sentences.
function fileWarnings(found, {unused = false} = {}) {
    const out = [];
    for (const m of found.missing) {
        out.push(`${m.path}, named at ${m.by}, was not picked: Open model… (or drop it here) to add it.`);
    }
    for (const o of found.outside) {
        out.push(`${o.by} names ${o.reference}, outside the scene's folder: the server will not read it.`);
    }
    if (unused && found.unused.length) out.push(`Not named by the model, not sent: ${found.unused.join(", ")}.`);
    return out;
}

// Opens files: an OBJ among them becomes the scene (framed as `tessera scene model.obj` frames
// it); files without an OBJ are added to those picked before (a texture the model lacked).
async function openFiles(list) {
    const files = [...list].filter((f) => f.size !== undefined);
    if (files.length === 0) return;
    const {model, others} = chooseModel(files);
    const names = new Set(files.map((f) => f.name));
    pickedFiles = model ? files : [...pickedFiles.filter((f) => !names.has(f.name)), ...files];
    picked = pickedByName(pickedFiles);
    showFilesBar();
    const warnings = [];
    if (model) {
        const obj = readObj(await model.text());
        if (!obj.bounds) warnings.push(`${model.name} has no vertex (no v line): framed as a unit box.`);
        const bounds = obj.bounds || {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5]};
        if (others.length) warnings.push(`One model at a time: ${others.join(", ")} not used.`);
        editor.setText(framedScene(bounds, model.name));
        sceneChanged();
        saveScene();
        notice(`Opened ${model.name} (${obj.vertices} vertices), framed as the CLI's quick look does. ` +
               "Edit the scene, then Render.");
    } else {
        notice(`Added ${files.map((f) => f.name).join(", ")} to the files sent with the scene.`);
    }
    const parsed = parseJson(editor.text);
    const scene = parsed.error ? null : valueAt(parsed, "");
    warnings.push(...fileWarnings(await gatherParts(scene, picked), {unused: true}));
    showWarnings(warnings);
}

$("open-model").addEventListener("click", () => $("model-files").click());
$("model-files").addEventListener("change", (e) => {
    openFiles(e.target.files).finally(() => (e.target.value = ""));
});

// Files dropped on the scene pane: the same as picked (folders are not read).
{
    const pane = document.querySelector(".scene-pane");
    const hasFiles = (e) => e.dataTransfer && [...e.dataTransfer.types].includes("Files");
    pane.addEventListener("dragover", (e) => {
        if (!hasFiles(e)) return;
        e.preventDefault();
        e.dataTransfer.dropEffect = "copy";
        pane.classList.add("dropping");
    });
    pane.addEventListener("dragleave", (e) => {
        if (!pane.contains(e.relatedTarget)) pane.classList.remove("dropping");
    });
    pane.addEventListener("drop", (e) => {
        if (!hasFiles(e)) return;
        e.preventDefault();
        pane.classList.remove("dropping");
        openFiles(e.dataTransfer.files);
    });
}

$("files-clear").addEventListener("click", () => {
    pickedFiles = [];
    picked = pickedByName([]);
    showFilesBar();
    showWarnings([]);
});

// The body of a render of `text`: multipart with the files the scene names when any was
// picked, else the text as it is. Says what the scene names that was not picked.
async function sceneBody(text) {
    const json = /^\s*[{[]/.test(text);
    const plain = {body: text, headers: {"Content-Type": json ? "application/json" : "text/plain"}, warnings: []};
    if (!json) return plain;
    const parsed = parseJson(text);
    if (parsed.error) return plain;
    const found = await gatherParts(valueAt(parsed, ""), picked);
    plain.warnings = fileWarnings(found);
    if (found.parts.length === 0) return plain;
    const form = new FormData();
    form.append("scene", new Blob([text], {type: "application/json"}), "scene.json");
    for (const [name, file] of found.parts) form.append(name, file, name);
    // No Content-Type: the browser writes multipart/form-data with its boundary.
    return {body: form, headers: {}, warnings: plain.warnings, files: found.parts.map(([n]) => n)};
}

// ---- Warnings: the page's about files, the server's about the scene ----

let shownWarnings = [];

function showWarnings(list) {
    shownWarnings = [...new Set(list)];
    const box = $("warnings");
    box.hidden = shownWarnings.length === 0;
    $("warnings-title").textContent = shownWarnings.length === 1 ? "Warning" : `Warnings (${shownWarnings.length})`;
    $("warnings-list").replaceChildren(...shownWarnings.map((w) => {
        const li = document.createElement("li");
        li.textContent = w;
        return li;
    }));
}

function addWarnings(list) {
    if (list.length) showWarnings([...shownWarnings, ...list]);
}

// ---- The speed and accuracy controls: they edit the text, and read back from it ----

const knobs = [
    {el: $("k-samples"), pointer: "/render/samples", int: true},
    {el: $("k-sampler"), pointer: "/render/sampler"},
    {el: $("k-depth"), pointer: "/render/max_depth", int: true},
    {el: $("k-width"), pointer: "/image/width", int: true},
    {el: $("k-height"), pointer: "/image/height", int: true},
    {el: $("k-threshold"), pointer: "/render/adaptive/threshold"},
    {el: $("k-max-samples"), pointer: "/render/adaptive/max_samples", int: true},
];
const adaptiveBox = $("k-adaptive");

function readKnobs(parsed) {
    const usable = !parsed.error && parsed.root && parsed.root.type === "object";
    $("knobs").disabled = !usable;
    $("knobs-note").textContent = usable ? "" : "(fix the JSON to use these)";
    if (!usable) return;
    for (const k of knobs) {
        if (document.activeElement === k.el && k.el.dataset.dirty) continue;
        const v = valueAt(parsed, k.pointer);
        const def = defaultAt(k.pointer);
        const shown = v === undefined ? def : v;
        k.el.value = shown === undefined || typeof shown === "object" ? "" : String(shown);
        k.el.classList.toggle("is-default", v === undefined);
        k.el.title = v !== undefined ? k.pointer : def === undefined
            ? "not in the scene: the server's default" : `not in the scene: the default, ${def}`;
    }
    const adaptive = valueAt(parsed, "/render/adaptive");
    adaptiveBox.checked = adaptive !== undefined;
    $("k-threshold").disabled = !adaptiveBox.checked;
    $("k-max-samples").disabled = !adaptiveBox.checked;
}

function applyEdit(pointer, value) {
    let edit;
    try {
        edit = editAt(editor.text, pointer, value);
    } catch (e) {
        notice(`Cannot change ${pointer}: ${e.message}.`, "warn");
        return;
    }
    if (edit) editor.replaceRange(edit.from, edit.to, edit.insert);
    sceneChanged();
}

for (const k of knobs) {
    k.el.addEventListener("input", () => (k.el.dataset.dirty = "1"));
    k.el.addEventListener("change", () => {
        delete k.el.dataset.dirty;
        let value = k.el.value;
        if (k.el.type === "number") {
            value = Number(value);
            const bad = k.el.value === "" || !Number.isFinite(value) ||
                        (k.int && !Number.isInteger(value)) || !k.el.checkValidity();
            if (bad) {
                k.el.reportValidity();
                return;
            }
        }
        applyEdit(k.pointer, value);
    });
}

adaptiveBox.addEventListener("change", () => {
    if (adaptiveBox.checked) {
        // The format's adaptive defaults, with room for at least the samples already asked.
        const samples = Number($("k-samples").value) || 1;
        const adaptive = {...defaultAt("/render/adaptive")};
        if (!(adaptive.max_samples >= samples)) adaptive.max_samples = samples;
        applyEdit("/render/adaptive", adaptive);
    } else {
        applyEdit("/render/adaptive", undefined);
    }
});

// ---- Errors in the scene, at their place ----

function showSceneError(message, line, offset, hint = "", column = 0) {
    const box = $("scene-error");
    box.replaceChildren();
    const strong = document.createElement("strong");
    strong.textContent = line ? `Line ${line}` + (column ? `, column ${column}` : "") : "The scene";
    // The server's message for malformed JSON starts with its place, which the heading says.
    message = message.replace(/^line \d+, column \d+: /, "");
    const jump = document.createElement("button");
    jump.type = "button";
    jump.className = "linklike";
    jump.append(strong);
    jump.addEventListener("click", () => editor.setCursor(offset));
    box.append(jump, document.createTextNode(": " + message));
    if (hint) {
        const h = document.createElement("span");
        h.className = "muted";
        h.textContent = " " + hint;
        box.append(h);
    }
    box.hidden = false;
    if (line) {
        editor.setCursor(offset);
        editor.markLine(line, message);
    }
}

function hideSceneError() {
    $("scene-error").hidden = true;
}

// The server's error for the text that was sent, put at its place in the editor.
function placeError(error, sentText) {
    const text = editor.text;
    if (error.code === "malformed_json" && error.line) {
        const base = text === sentText ? text : sentText;
        const offset = offsetOfLineByteColumn(base, error.line, error.column || 1);
        showSceneError(error.message, error.line, Math.min(offset, text.length), "", error.column);
        return;
    }
    if (typeof error.path === "string") {
        const place = locatePointer(parseJson(text), error.path);
        const {line} = lineColumnOf(text, place.offset);
        const hint = place.exact || error.path === "" ? "" :
            "(the value is not there: the line marked is the object that lacks it)";
        showSceneError(error.message, line, place.offset, hint);
        return;
    }
    if (error.line) {
        const offset = offsetOfLineByteColumn(text, error.line, error.column || 1);
        showSceneError(error.message, error.line, offset);
        return;
    }
    showSceneError(error.message, 0, 0);
}

// ---- The image pane: state, progress, statistics ----

const ui = {
    canvas: $("canvas"),
    ctx: $("canvas").getContext("2d"),
    final: $("final"),
    stage: $("stage"),
    download: $("download"),
};
let objectUrl = null;

function setState(state, text) {
    const badge = $("state");
    badge.textContent = state;
    badge.className = `badge ${state}`;
    $("status-text").textContent = text;
    document.body.dataset.state = state;
}

function setProgress(fraction) {
    const pct = Math.max(0, Math.min(100, fraction * 100));
    $("progress-bar").style.width = `${pct}%`;
    $("progress").setAttribute("aria-valuenow", String(Math.round(pct)));
}

function setStats({elapsed, tiles, raysPerS, rays}) {
    if (elapsed !== undefined) $("s-elapsed").textContent = seconds(elapsed);
    if (tiles !== undefined) $("s-tiles").textContent = tiles;
    if (raysPerS !== undefined) $("s-rays").textContent = raysPerS;
    if (rays !== undefined) $("s-raycount").textContent = rays;
}

let noticeTimer = 0;
function notice(text, kind = "info", {sticky = false, action} = {}) {
    const box = $("notice");
    clearTimeout(noticeTimer);
    box.replaceChildren(document.createTextNode(text));
    if (action) {
        const b = document.createElement("button");
        b.type = "button";
        b.className = "quiet";
        b.textContent = action.label;
        b.addEventListener("click", action.run);
        box.append(" ", b);
    }
    box.className = `notice ${kind}`;
    box.hidden = false;
    if (!sticky) noticeTimer = setTimeout(() => (box.hidden = true), 8000);
}

function clearNotice() {
    clearTimeout(noticeTimer);
    $("notice").hidden = true;
}

// A new render is on its way: what the pane shows is the previous one until it starts.
function paneAwaits() {
    setProgress(0);
    setStats({elapsed: undefined, tiles: "–", raysPerS: "–", rays: "–"});
    $("s-elapsed").textContent = "–";
    $("s-rays").classList.remove("pending");
    if (!ui.stage.classList.contains("empty")) ui.stage.classList.add("stale");
}

function showCanvas(width, height) {
    ui.stage.classList.remove("stale");
    if (objectUrl) URL.revokeObjectURL(objectUrl);
    objectUrl = null;
    ui.canvas.width = width;
    ui.canvas.height = height;
    ui.stage.style.setProperty("--aspect", `${width} / ${height}`);
    // Not yet rendered: a quiet checkerboard, which the tiles cover as they arrive.
    const dark = matchMedia("(prefers-color-scheme: dark)").matches;
    ui.ctx.fillStyle = dark ? "#1f242c" : "#e9ecf1";
    ui.ctx.fillRect(0, 0, width, height);
    ui.ctx.fillStyle = dark ? "#262c35" : "#dfe3ea";
    for (let y = 0; y < height; y += 16) {
        for (let x = (y / 16) % 2 ? 16 : 0; x < width; x += 32) ui.ctx.fillRect(x, y, 16, 16);
    }
    ui.canvas.hidden = false;
    ui.final.hidden = true;
    ui.final.removeAttribute("src");
    ui.download.hidden = true;
    ui.stage.classList.remove("empty");
    $("image-info").textContent = `${width} × ${height}`;
}

// ---- A render: one job, from POST to its last event ----

let current = null;

class RenderJob {
    constructor(text) {
        this.text = text;
        this.active = true;       // not yet ended (as far as the page knows)
        this.id = null;
        this.pending = [];        // tiles announced, not painted yet
        this.tilesDone = 0;
        this.tilesTotal = 0;
        this.fetching = false;
        this.lastFetch = 0;
        this.fetchTimer = 0;
        this.paintsLive = 0;      // images painted while the job was still running
        this.elapsed = 0;         // as of the last status
        this.elapsedAt = performance.now();
        this.state = "sending";
        const parsed = parseJson(text);
        this.width = Number(valueAt(parsed, "/image/width")) || Number(defaultAt("/image/width")) || 1;
        this.height = Number(valueAt(parsed, "/image/height")) || Number(defaultAt("/image/height")) || 1;
    }

    isCurrent() {
        return current === this;
    }

    async start(retried = false) {
        setState("sending", "Sending the scene…");
        $("cancel").disabled = false;
        // JSON as JSON; anything else the server sniffs (an NFF scene pasted in works too).
        // With the picked files the scene names: multipart.
        let sent;
        try {
            sent = await sceneBody(this.text);
        } catch (e) {
            return this.stopped("error", `A picked file could not be read (${e.message}): open it again.`);
        }
        if (!this.isCurrent() || this.cancelRequested) return;
        this.files = sent.files || [];
        showWarnings(sent.warnings);
        let res;
        try {
            res = await apiFetch("/v1/jobs", {method: "POST", headers: sent.headers, body: sent.body});
        } catch (e) {
            return this.stopped("error", `Cannot reach the server: ${e.message}.`);
        }
        if (res.status === 202) {
            const info = await res.json();
            this.id = info.id;
            this.links = info;
            addWarnings(serverWarnings(res.headers.get("X-Tessera-Warnings"), info));
            if (!this.isCurrent() || this.cancelRequested) {
                // Cancelled or replaced while the scene was on its way.
                apiFetch(info.status, {method: "DELETE"}).catch(() => {});
                return;
            }
            this.begin(info);
            return;
        }
        if (!this.isCurrent()) return;
        const body = await res.json().catch(() => null);
        const error = (body && body.error) || {code: "error", message: `${res.status} ${res.statusText}`};
        if (res.status === 503) return this.busy(error, res, retried);
        if (res.status === 401) {
            // The token dialog was dismissed: nothing was sent to render.
            return this.stopped("refused", "The server needs a token: Render asks for it again.");
        }
        this.refused(res.status, error);
    }

    // 503: not a failure of the page. Wait as long as the server asks, and try once more.
    busy(error, res, retried) {
        const wait = Math.max(1, parseInt(res.headers.get("Retry-After") || "1", 10) || 1);
        const what = error.code === "draining" ? "The server is shutting down" : "The server is busy";
        if (retried) {
            this.active = false;
            $("cancel").disabled = true;
            setState("busy", `${what}: it still has no room for this render.`);
            notice(`${what} (${error.message}).`, "warn", {
                sticky: true,
                action: {label: "Retry now", run: () => startRender()},
            });
            return;
        }
        let left = wait;
        const tick = () => {
            if (!this.isCurrent() || this.cancelRequested) return;
            if (left <= 0) {
                clearNotice();
                this.start(true);
                return;
            }
            setState("busy", `${what}: retrying in ${left} s.`);
            notice(`${what}: retrying in ${left} s (${error.message}).`, "warn", {sticky: true});
            left--;
            this.retryTimer = setTimeout(tick, 1000);
        };
        tick();
    }

    refused(status, error) {
        this.active = false;
        $("cancel").disabled = true;
        const what = status === 413 ? "over a limit of the server" : status === 422 ? "not a valid scene"
                   : error.code === "malformed_json" ? "not well-formed JSON"
                   : error.code === "malformed_nff" ? "not readable as NFF" : "refused";
        setState("refused", `The server refused the scene: ${what}. The message is under the editor.`);
        placeError(error, this.text);
    }

    begin(info) {
        this.state = "queued";
        setState("queued", "Queued: waiting for a free render slot on the server…");
        showCanvas(this.width, this.height);
        ui.stage.classList.add("live");
        setProgress(0);
        setStats({elapsed: 0, tiles: "0", raysPerS: "after tracing", rays: "–"});
        $("s-rays").title = "the server counts the rays when tracing ends";
        $("s-rays").classList.add("pending");

        // fetch(), not EventSource, so that the token goes in a header (event-stream.js).
        this.events = new FetchEventSource(info.events, {
            fetch: apiFetch,
            onEvent: (e) => {
                if (e.type === "tile") this.tile(JSON.parse(e.data));
                else if (["done", "failed", "cancelled"].includes(e.type)) this.ended(e.type, JSON.parse(e.data));
            },
            onError: () => {
                // Closed by the server before the end (too many streams: 503): the status
                // polls and whole images carry on instead.
                if (this.events.readyState === CLOSED && this.active) this.noEvents = true;
            },
        });

        this.pollTimer = setInterval(() => this.poll(), kPollEveryMs);
        this.clockTimer = setInterval(() => this.clock(), 100);
        this.poll();
    }

    tile(t) {
        if (!this.active) return;
        this.pending.push(t);
        this.tilesDone++;
        if (this.state === "queued") this.running();
        // The tile's place lights up at once; its pixels follow with the next image.
        ui.ctx.fillStyle = "rgba(120, 170, 255, 0.35)";
        ui.ctx.fillRect(t.x, t.y, t.w, t.h);
        this.showProgress();
        this.scheduleImage();
    }

    running() {
        this.state = "running";
        setState("running", "Rendering…");
    }

    showProgress() {
        const total = this.tilesTotal || 0;
        const fraction = total ? this.tilesDone / total : 0;
        setProgress(fraction);
        setStats({tiles: total ? `${this.tilesDone} / ${total}` : String(this.tilesDone)});
        if (this.state === "running" && total) {
            const elapsed = this.elapsedNow();
            let text = `Rendering… ${Math.floor(fraction * 100)}%`;
            if (fraction > 0.05 && fraction < 1) {
                text += ` · about ${seconds((elapsed * (1 - fraction)) / fraction)} left`;
            }
            $("status-text").textContent = text;
        }
    }

    elapsedNow() {
        return this.active ? this.elapsed + (performance.now() - this.elapsedAt) : this.elapsed;
    }

    clock() {
        if (this.active && this.isCurrent()) setStats({elapsed: this.elapsedNow()});
    }

    async poll() {
        if (!this.active || !this.id) return;
        let status;
        try {
            const res = await apiFetch(this.links.status, {cache: "no-store"});
            if (!res.ok) return;
            status = await res.json();
        } catch {
            return;
        }
        if (!this.active) return;
        this.elapsed = status.elapsed_ms;
        this.elapsedAt = performance.now();
        this.tilesTotal = status.tiles_total;
        if (status.state === "running" && this.state === "queued") this.running();
        if (this.noEvents && status.tiles_done > this.tilesDone) {
            this.tilesDone = status.tiles_done;
            this.pending.push({x: 0, y: 0, w: this.width, h: this.height});
            this.scheduleImage();
        }
        this.showProgress();
        if (["done", "failed", "cancelled"].includes(status.state) && this.noEvents) {
            this.ended(status.state, status);
        }
    }

    scheduleImage() {
        if (this.fetching || this.fetchTimer) return;
        // A large image takes long to encode and send: then it is fetched less often.
        const every = Math.max(kImageEveryMs, 3 * (this.fetchMs || 0));
        const wait = Math.max(0, this.lastFetch + every - performance.now());
        this.fetchTimer = setTimeout(() => {
            this.fetchTimer = 0;
            this.paintImage();
        }, wait);
    }

    // Paints the tiles announced so far from the image so far (which has at least those).
    async paintImage() {
        const rects = this.pending.splice(0);
        if (rects.length === 0) return;
        this.fetching = true;
        this.lastFetch = performance.now();
        try {
            const res = await apiFetch(this.links.image, {cache: "no-store"});
            if (res.ok) {
                const bitmap = await createImageBitmap(await res.blob());
                this.fetchMs = performance.now() - this.lastFetch;
                if (this.isCurrent()) {
                    if (this.active) this.paintsLive++;
                    for (const r of rects) {
                        ui.ctx.drawImage(bitmap, r.x, r.y, r.w, r.h, r.x, r.y, r.w, r.h);
                    }
                }
                bitmap.close();
            }
        } catch {
            // The next image paints them.
            this.pending.unshift(...rects);
        }
        this.fetching = false;
        if (this.pending.length && this.active) this.scheduleImage();
    }

    async ended(state, status) {
        if (!this.active) return;
        this.active = false;
        this.state = state;
        this.events?.close();
        clearInterval(this.pollTimer);
        clearInterval(this.clockTimer);
        clearTimeout(this.fetchTimer);
        if (!this.isCurrent()) return;
        addWarnings(serverWarnings(null, status));
        $("cancel").disabled = true;
        ui.stage.classList.remove("live");
        this.elapsed = status.elapsed_ms;
        this.tilesTotal = status.tiles_total;
        this.tilesDone = status.tiles_done;
        const raysPerS = status.rays && status.render_ms > 0 ? status.rays / (status.render_ms / 1000) : undefined;
        setStats({
            elapsed: status.elapsed_ms,
            tiles: `${status.tiles_done} / ${status.tiles_total}`,
            raysPerS: raysPerS === undefined ? "–" : count(raysPerS),
            rays: count(status.rays),
        });
        $("s-rays").title = status.render_ms ? `over ${seconds(status.render_ms)} of tracing` : "";
        $("s-rays").classList.remove("pending");
        setProgress(status.tiles_total ? status.tiles_done / status.tiles_total : 1);
        if (state === "done") {
            setState("done", `Done in ${seconds(status.elapsed_ms)}.`);
            await this.showFinal(status);
        } else if (state === "cancelled") {
            setState("cancelled", `Cancelled after ${seconds(status.elapsed_ms)}, with ` +
                                  `${status.tiles_done} of ${status.tiles_total} tiles.`);
            this.pending = [{x: 0, y: 0, w: this.width, h: this.height}];
            await this.paintImage();
        } else {
            const message = status.error ? status.error.message : "the render failed";
            setState("failed", `The render failed: ${message}`);
            this.pending = [{x: 0, y: 0, w: this.width, h: this.height}];
            await this.paintImage();
        }
    }

    // The final PNG, exactly as the server encoded it: shown, and offered for download.
    async showFinal(status) {
        let blob;
        try {
            const res = await apiFetch(this.links.image, {cache: "no-store"});
            if (!res.ok) throw new Error(`status ${res.status}`);
            blob = await res.blob();
        } catch (e) {
            notice(`The image could not be fetched: ${e.message}.`, "warn");
            return;
        }
        if (!this.isCurrent()) return;
        this.finalBlob = blob;
        if (objectUrl) URL.revokeObjectURL(objectUrl);
        objectUrl = URL.createObjectURL(blob);
        ui.final.src = objectUrl;
        await ui.final.decode().catch(() => {});
        if (!this.isCurrent()) return;
        ui.final.hidden = false;
        ui.canvas.hidden = true;
        const name = ($("example").value && editor.text === examples[$("example").value]
            ? $("example").value : "scene") + ".png";
        ui.download.href = objectUrl;
        ui.download.download = name;
        ui.download.hidden = false;
        const samples = status.samples && status.width ? status.samples / (status.width * status.height) : 0;
        $("image-info").textContent = `${status.width} × ${status.height} · ${bytes(blob.size)}` +
            (samples ? ` · ${samples.toFixed(samples < 10 ? 1 : 0)} samples/px` : "");
    }

    // Cancel: a job not yet accepted is dropped when its answer comes; an accepted one is
    // deleted, and its end shown from the answer (or from its last event).
    async cancel() {
        this.cancelRequested = true;
        clearTimeout(this.retryTimer);
        if (!this.active) return;
        if (!this.id) {
            this.stopped("cancelled", "Cancelled before the server took it.");
            return;
        }
        setState("cancelling", "Cancelling…");
        try {
            const res = await apiFetch(this.links.status, {method: "DELETE"});
            const status = await res.json();
            if (res.status === 200 && ["done", "failed", "cancelled"].includes(status.state)) {
                await this.ended(status.state, status);
            }
        } catch {
            // Its last event still ends it.
        }
    }

    stopped(state, text) {
        this.active = false;
        clearInterval(this.pollTimer);
        clearInterval(this.clockTimer);
        if (!this.isCurrent()) return;
        $("cancel").disabled = true;
        setState(state, text);
    }
}

async function startRender() {
    // A number typed into a control but not yet committed (Ctrl+Enter from inside it) counts.
    const focused = document.activeElement;
    if (focused && focused.dataset && focused.dataset.dirty) focused.dispatchEvent(new Event("change"));
    hideSceneError();
    editor.markLine(0);
    clearNotice();
    paneAwaits();
    const previous = current;
    const job = new RenderJob(editor.text);
    if (previous && previous.active) {
        // One render at a time: the new scene replaces the one still rendering.
        const tiles = previous.tilesTotal ? ` at ${previous.tilesDone} of ${previous.tilesTotal} tiles` : "";
        await previous.cancel();
        notice(`The previous render was cancelled${tiles} to start this one.`, "info");
    }
    current = job;
    job.start();
}

$("render").addEventListener("click", startRender);
$("cancel").addEventListener("click", () => current && current.cancel());
document.addEventListener("keydown", (e) => {
    if (e.key === "Enter" && (e.ctrlKey || e.metaKey)) {
        e.preventDefault();
        startRender();
    }
});
// Leaving the page ends its render: nobody is left to watch it.
window.addEventListener("pagehide", () => {
    if (current && current.active && current.id) {
        fetch(current.links.status, withToken({method: "DELETE", keepalive: true}, apiFetch.token()))
            .catch(() => {});
    }
});

// ---- Tabs ----

const tabs = [
    {tab: $("tab-render"), panel: $("panel-render"), hash: ""},
    {tab: $("tab-chart"), panel: $("panel-chart"), hash: "#speed-accuracy"},
];
let chartsShown = false;

function selectTab(index, {focus = false, push = true} = {}) {
    tabs.forEach((t, i) => {
        const on = i === index;
        t.tab.setAttribute("aria-selected", String(on));
        t.tab.tabIndex = on ? 0 : -1;
        t.panel.hidden = !on;
    });
    if (focus) tabs[index].tab.focus();
    if (push && location.hash !== tabs[index].hash) {
        history.replaceState(null, "", tabs[index].hash || location.pathname);
    }
    if (index === 1 && !chartsShown) {
        chartsShown = true;
        showCharts($("charts"), $("chart-meta"), $("metric"));
    }
}

tabs.forEach((t, i) => {
    t.tab.addEventListener("click", () => selectTab(i));
    t.tab.addEventListener("keydown", (e) => {
        if (e.key === "ArrowRight" || e.key === "ArrowLeft") {
            e.preventDefault();
            selectTab((i + (e.key === "ArrowRight" ? 1 : tabs.length - 1)) % tabs.length, {focus: true});
        }
    });
});
window.addEventListener("hashchange", () => selectTab(location.hash === "#speed-accuracy" ? 1 : 0, {push: false}));

// ---- Start ----

selectTab(location.hash === "#speed-accuracy" ? 1 : 0, {push: false});
setState("idle", "Pick an example or write a scene, then Render (Ctrl+Enter).");
// The controls need the defaults to show what a scene leaves out: read once both are in.
Promise.all([loadDefaults(), loadExamples()]).then(sceneChanged);

// For the browser tests and the curious: the page's pieces, read-only.
window.tessera = {editor, get job() { return current; }, get warnings() { return [...shownWarnings]; },
                  get files() { return pickedFiles.map((f) => f.name); }};
