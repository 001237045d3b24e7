// The web page of tessera-server in a real browser: Debian's chromium (never a browser
// download) driven by playwright-core, against a real tessera-server started here on a free
// port. Builds nothing: TESSERA_SERVER names the server (ctest gives it), TESSERA_E2E_OUT the
// folder for the screenshots of each state, CHROMIUM the browser (default /usr/bin/chromium).
// TESSERA_README_SHOT, when set, is where the mid-render screenshot is also saved.
//
//   node --test tests/e2e/page.test.js        (tests/e2e/run.sh installs playwright-core first)
import assert from "node:assert/strict";
import {spawn} from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import {after, before, test} from "node:test";
import {fileURLToPath} from "node:url";
import {chromium} from "playwright-core";
import {framedScene, readObj} from "../../server/web/model-files.js";
import {kTextureRgb, texturedModel, writeTexturedModel} from "./textured-model.js";

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, "../..");
// Sanitizer builds trace several times slower: their ctest entry sets this factor, and every
// wait below is scaled by it.
const slowdown = Number(process.env.TESSERA_E2E_SLOWDOWN || 1);
const ms = (n) => n * slowdown;
const serverBin = process.env.TESSERA_SERVER || path.join(repo, "build/release/server/tessera-server");
const outDir = process.env.TESSERA_E2E_OUT || path.join(repo, "build/release/e2e-screenshots");
const chromiumBin = process.env.CHROMIUM || "/usr/bin/chromium";
const readmeShot = process.env.TESSERA_README_SHOT || "";
const scenes = path.join(repo, "scenes");
const fixtures = path.join(here, "fixtures");

const kWide = {width: 1280, height: 800};
const kPhone = {width: 390, height: 844};

// ---- The server ----

// Starts tessera-server on a free port (--port 0; it prints the one it got).
async function startServer(extra = []) {
    const args = ["--host", "127.0.0.1", "--port", "0", "--threads", "1",
                  "--examples-dir", scenes, ...extra];
    const proc = spawn(serverBin, args, {stdio: ["ignore", "pipe", "pipe"]});
    let stderr = "";
    proc.stderr.on("data", (d) => {
        stderr += d;
        if (stderr.length > 1 << 20) stderr = stderr.slice(-(1 << 19));
    });
    const url = await new Promise((resolve, reject) => {
        let out = "";
        const timer = setTimeout(() => reject(new Error(`no listening line from ${serverBin}:\n${stderr}`)), 15000);
        proc.stdout.on("data", (d) => {
            out += d;
            const m = /listening on (http:\/\/\S+\/)/.exec(out);
            if (m) {
                clearTimeout(timer);
                resolve(m[1]);
            }
        });
        proc.on("exit", (code) => {
            clearTimeout(timer);
            reject(new Error(`${serverBin} exited with ${code} before listening:\n${stderr}`));
        });
        proc.on("error", reject);
    });
    return {url, proc, stderr: () => stderr};
}

// SIGTERM drains it; the browser's idle keep-alive connections could hold it up to 5 s more,
// which a test need not wait for.
async function stopServer(server) {
    if (!server || server.proc.exitCode !== null) return;
    const exited = new Promise((resolve) => server.proc.on("exit", resolve));
    server.proc.kill("SIGTERM");
    const timer = setTimeout(() => server.proc.kill("SIGKILL"), 2000);
    await exited;
    clearTimeout(timer);
}

// ---- The browser ----

let server;          // the one most tests use: one render slot, no queue (so 503 is easy)
let browser;         // a persistent context on a fresh user-data dir
let profile;
const pageErrors = [];
const policyViolations = [];  // console messages of the browser refusing something by the CSP

before(async () => {
    fs.mkdirSync(outDir, {recursive: true});
    // --max-rays: the long scene below (minutes on one thread) is over the default worst case.
    server = await startServer(["--max-concurrent", "1", "--max-queue", "0",
                                "--charts-dir", fixtures, "--max-rays", "1e13"]);
    profile = fs.mkdtempSync(path.join(os.tmpdir(), "tessera-e2e-chromium-"));
    const args = ["--headless=new", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--disable-default-apps", "--no-default-browser-check"];
    if (process.getuid && process.getuid() === 0) args.push("--no-sandbox");
    browser = await chromium.launchPersistentContext(profile, {
        executablePath: chromiumBin,
        headless: true,
        args,
        viewport: kWide,
    });
});

after(async () => {
    await browser?.close();
    await stopServer(server);
    // The server's access log, for when a check failed.
    if (server) fs.writeFileSync(path.join(outDir, "server.log"), server.stderr());
    if (profile) fs.rmSync(profile, {recursive: true, force: true});
});

// A new page on `url` (its examples loaded), recording what goes wrong in it.
async function openPage(url, viewport = kWide) {
    const page = await browser.newPage();
    page.setDefaultTimeout(ms(30000));
    await page.setViewportSize(viewport);
    const log = {console: [], errors: []};
    page.on("console", (m) => {
        if (m.type() === "error") log.console.push(m.text());
        if (/Content Security Policy|Refused to/i.test(m.text())) policyViolations.push(m.text());
    });
    page.on("pageerror", (e) => {
        log.errors.push(e.message);
        pageErrors.push(e.message);
    });
    let response = await page.goto(url);
    // A scene saved by an earlier page of this profile would load instead of the example.
    if (await page.evaluate(() => localStorage.length > 0)) {
        await page.evaluate(() => localStorage.clear());
        response = await page.reload();
    }
    await page.waitForFunction(() => document.querySelector("#editor textarea").value.length > 0);
    return {page, log, response};
}

async function shot(page, name, options = {}) {
    const file = path.join(outDir, name);
    await page.screenshot({path: file, ...options});
    return file;
}

const textOf = (page) => page.inputValue("#editor textarea");
const stateOf = (page) => page.textContent("#state");

async function setText(page, text) {
    await page.fill("#editor textarea", text);
}

// Sets a number control as a person does: type, then Enter (its change event).
async function setKnob(page, selector, value) {
    await page.fill(selector, String(value));
    await page.press(selector, "Enter");
}

async function waitState(page, state, timeout = ms(30000)) {
    await page.waitForFunction((s) => document.querySelector("#state").textContent === s, state,
                               {timeout});
}

// The job the page shows now: {id, state, tilesDone, tilesTotal, paintsLive, active}.
function pageJob(page) {
    return page.evaluate(() => {
        const j = window.tessera.job;
        return j && {id: j.id, state: j.state, tilesDone: j.tilesDone, tilesTotal: j.tilesTotal,
                     paintsLive: j.paintsLive, active: j.active};
    });
}

async function jobStatus(id) {
    const res = await fetch(`${server.url}v1/jobs/${id}`);
    return res.json();
}

// The line (1-based) the gutter marks, and the cursor's line and column.
function marks(page) {
    return page.evaluate(() => {
        const lines = [...document.querySelectorAll(".gutter-lines div")];
        const area = document.querySelector("#editor textarea");
        const before = area.value.slice(0, area.selectionStart);
        return {
            marked: lines.findIndex((d) => d.classList.contains("marked")) + 1,
            markedCount: lines.filter((d) => d.classList.contains("marked")).length,
            line: before.split("\n").length,
            column: before.length - before.lastIndexOf("\n"),
            focused: document.activeElement === area,
        };
    });
}

// A slow scene: soft-shadows with many samples a pixel (minutes on one thread).
function longScene(samples = 64) {
    const scene = JSON.parse(fs.readFileSync(path.join(scenes, "soft-shadows.json"), "utf8"));
    scene.render.samples = samples;
    return JSON.stringify(scene, null, 2);
}

// ---- The checks ----

test("the page loads without console errors, under its strict policy", async () => {
    const {page, log, response} = await openPage(server.url);
    const policy = response.headers()["content-security-policy"];
    assert.match(policy, /default-src 'self'/);
    assert.doesNotMatch(policy, /unsafe-inline/);
    const names = await page.$$eval("#example option", (os) => os.map((o) => o.value));
    for (const name of ["whitted", "glass", "soft-shadows", "mesh-obj", "minimal"]) {
        assert.ok(names.includes(name), `example ${name} in the picker: ${names}`);
    }
    assert.equal(await page.inputValue("#example"), "whitted");
    const text = await textOf(page);
    assert.deepEqual(JSON.parse(text), JSON.parse(fs.readFileSync(path.join(scenes, "whitted.json"), "utf8")));
    assert.match(text, /\n  "camera": \{\n/, "formatted with two spaces");
    assert.equal(await page.inputValue("#k-depth"), String(JSON.parse(text).render.max_depth));
    assert.equal(await stateOf(page), "idle");
    await page.waitForTimeout(300);  // anything late (a stylesheet, a font, the icon)
    await shot(page, "01-loaded.png");
    assert.deepEqual(log.console, [], "console errors while loading");
    assert.deepEqual(log.errors, [], "page errors while loading");
    await page.close();
});

let renderPage;  // the page of the next checks, with a finished render

test("an example renders and its tiles appear before the job ends", async () => {
    const {page} = await openPage(server.url);
    renderPage = page;
    await page.selectOption("#example", "soft-shadows");
    await page.waitForFunction(() => document.querySelector("#editor textarea").value.includes('"rect"'));
    // One control, to render what the text says after it changed it.
    await setKnob(page, "#k-depth", 5);
    assert.equal(JSON.parse(await textOf(page)).render.max_depth, 5);
    await page.click("#render");
    await page.waitForFunction(() => {
        const j = window.tessera.job;
        return j && j.active && j.paintsLive > 0 && j.tilesDone < j.tilesTotal;
    }, null, {timeout: ms(30000)});
    const mid = await pageJob(page);
    assert.ok(mid.active && mid.tilesDone > 0 && mid.tilesDone < mid.tilesTotal, JSON.stringify(mid));
    assert.equal(await stateOf(page), "running");
    assert.equal((await jobStatus(mid.id)).state, "running");
    // Past half the tiles, for the picture (or the end, on a fast machine).
    await page.waitForFunction(() => {
        const j = window.tessera.job;
        return !j.active || j.tilesDone >= 0.6 * j.tilesTotal;
    }, null, {timeout: ms(60000)});
    const file = await shot(page, "02-rendering.png");
    if (readmeShot) fs.copyFileSync(file, readmeShot);
    await waitState(page, "done", ms(60000));
    await page.waitForSelector("#final:not([hidden])");
    await page.waitForSelector("#download:not([hidden])");
    const done = await pageJob(page);
    assert.equal(done.tilesDone, done.tilesTotal);
    assert.ok(done.paintsLive > 0);
    assert.match(await page.textContent("#s-rays"), /\d/, "rays per second once done");
    assert.match(await page.textContent("#s-elapsed"), /\d/);
    await shot(page, "03-done.png");
});

test("the final image equals the PNG of POST /v1/render for the same scene, byte for byte", async () => {
    const page = renderPage;
    const text = await textOf(page);
    const direct = await fetch(`${server.url}v1/render`, {
        method: "POST", headers: {"Content-Type": "application/json"}, body: text,
    });
    assert.equal(direct.status, 200);
    const expected = Buffer.from(await direct.arrayBuffer());
    const shown = await page.evaluate(async () => {
        const img = document.querySelector("#final");
        const link = document.querySelector("#download");
        // The bytes behind the blob: URL the image and the link show (the page's policy keeps
        // fetch() to its own origin, so they are read from the job's Blob itself).
        const bytes = new Uint8Array(await window.tessera.job.finalBlob.arrayBuffer());
        let s = "";
        for (const b of bytes) s += String.fromCharCode(b);
        return {png: btoa(s), same: link.href === img.src, name: link.download,
                natural: [img.naturalWidth, img.naturalHeight]};
    });
    const got = Buffer.from(shown.png, "base64");
    assert.equal(got.length, expected.length, "PNG sizes");
    assert.ok(got.equals(expected), "the page's PNG is the server's PNG");
    assert.ok(shown.same, "the download link is the image shown");
    assert.equal(shown.name, "scene.png");  // the example's text was changed (max_depth 5)
    assert.deepEqual(shown.natural, [640, 480]);
});

test("the controls edit the scene text, and read back what is typed", async () => {
    const page = renderPage;
    const before = (await textOf(page)).split("\n");
    await page.selectOption("#k-sampler", "sobol");
    let text = await textOf(page);
    assert.equal(JSON.parse(text).render.sampler, "sobol");
    // A value that was not there is added at its place; the rest of the text stays as it was.
    const after = text.split("\n");
    assert.equal(after.length, before.length + 1);
    assert.deepEqual(after.filter((l) => !l.includes('"sampler"')), before);

    await page.check("#k-adaptive");
    assert.deepEqual(JSON.parse(await textOf(page)).render.adaptive, {threshold: 0.01, max_samples: 64});
    await setKnob(page, "#k-threshold", 0.05);
    assert.equal(JSON.parse(await textOf(page)).render.adaptive.threshold, 0.05);
    await page.uncheck("#k-adaptive");
    assert.equal(JSON.parse(await textOf(page)).render.adaptive, undefined);

    await setKnob(page, "#k-depth", 3);
    await setKnob(page, "#k-width", 320);
    await setKnob(page, "#k-height", 240);
    text = await textOf(page);
    const scene = JSON.parse(text);
    assert.equal(scene.render.max_depth, 3);
    assert.deepEqual(scene.image, {width: 320, height: 240});
    // Ctrl+Enter from inside a control renders its value even before it is committed.
    const previous = (await pageJob(page)).id;
    await page.fill("#k-samples", "2");
    await page.keyboard.press("Control+Enter");
    assert.equal(JSON.parse(await textOf(page)).render.samples, 2);
    await page.waitForFunction((id) => window.tessera.job.id && window.tessera.job.id !== id &&
                                       window.tessera.job.state === "done", previous, {timeout: ms(60000)});
    await setKnob(page, "#k-samples", 4);
    text = await textOf(page);
    // A value out of range is not written.
    await setKnob(page, "#k-samples", 0);
    assert.equal(JSON.parse(await textOf(page)).render.samples, 4);

    // Typing in the text moves the controls.
    await setText(page, text.replace('"max_depth": 3', '"max_depth": 6').replace('"sampler": "sobol"', '"sampler": "random"'));
    await page.waitForFunction(() => document.querySelector("#k-depth").value === "6");
    assert.equal(await page.inputValue("#k-sampler"), "random");
    // Malformed text turns them off rather than guessing.
    await setText(page, text.replace('"max_depth": 3,', '"max_depth": 3'));
    await page.waitForFunction(() => document.querySelector("#knobs").disabled);
    await setText(page, text);
    await page.waitForFunction(() => !document.querySelector("#knobs").disabled);
    await shot(page, "04-controls.png");
});

test("the controls show the format's defaults as the server serves them", async () => {
    const knobs = {"#k-samples": "/render/samples", "#k-sampler": "/render/sampler",
                   "#k-depth": "/render/max_depth", "#k-width": "/image/width",
                   "#k-height": "/image/height", "#k-threshold": "/render/adaptive/threshold",
                   "#k-max-samples": "/render/adaptive/max_samples"};
    const at = (scene, pointer) => pointer.split("/").slice(1).reduce((v, t) => v[t], scene);
    // What the page shows for a scene that leaves every control's key out.
    async function shown(page) {
        await setText(page, '{"objects": []}');
        await page.waitForFunction(() => document.querySelector("#k-depth").classList.contains("is-default"));
        const out = {};
        for (const sel of Object.keys(knobs)) {
            out[sel] = {value: await page.inputValue(sel), title: await page.getAttribute(sel, "title")};
        }
        return out;
    }
    const served = await (await fetch(`${server.url}v1/scene-defaults`)).json();
    let {page} = await openPage(server.url);
    for (const [sel, got] of Object.entries(await shown(page))) {
        const def = at(served.scene, knobs[sel]);
        assert.equal(got.value, String(def), sel);
        assert.equal(got.title, `not in the scene: the default, ${def}`, sel);
    }
    await page.close();

    // Other defaults from the route: the page shows those, so it keeps no copy of its own.
    const other = structuredClone(served);
    Object.assign(other.scene.render, {samples: 7, max_depth: 9, sampler: "sobol",
                                       adaptive: {threshold: 0.5, max_samples: 99}});
    Object.assign(other.scene.image, {width: 123, height: 45});
    await browser.route("**/v1/scene-defaults", (route) =>
        route.fulfill({status: 200, contentType: "application/json", body: JSON.stringify(other)}));
    try {
        ({page} = await openPage(server.url));
        const got = await shown(page);
        for (const sel of Object.keys(knobs)) {
            const def = at(other.scene, knobs[sel]);
            assert.equal(got[sel].value, String(def), sel);
            assert.match(got[sel].title, new RegExp(`the default, ${def}$`), sel);
        }
        // Turning adaptive on writes the served adaptive defaults.
        await page.check("#k-adaptive");
        assert.deepEqual(JSON.parse(await textOf(page)).render.adaptive, {threshold: 0.5, max_samples: 99});
        await page.close();

        // No defaults: the controls say so instead of guessing.
        await browser.unroute("**/v1/scene-defaults");
        await browser.route("**/v1/scene-defaults", (route) => route.fulfill({status: 500, body: "no"}));
        ({page} = await openPage(server.url));
        await page.waitForFunction(() => /defaults could not be loaded/.test(document.querySelector("#notice").textContent));
        const none = await shown(page);
        assert.equal(none["#k-samples"].value, "");
        assert.equal(none["#k-samples"].title, "not in the scene: the server's default");
        await page.close();
    } finally {
        await browser.unroute("**/v1/scene-defaults");
    }
});

test("Cancel stops a long job", async () => {
    const page = renderPage;
    await setText(page, longScene());
    await page.click("#render");
    await page.waitForFunction(() => window.tessera.job && window.tessera.job.tilesDone > 0, null, {timeout: ms(60000)});
    const running = await pageJob(page);
    const clicked = Date.now();
    await page.click("#cancel");
    await waitState(page, "cancelled", ms(15000));
    const took = Date.now() - clicked;
    const status = await jobStatus(running.id);
    assert.equal(status.state, "cancelled");
    assert.ok(status.tiles_done < status.tiles_total, JSON.stringify(status));
    assert.ok(took < 10000, `cancelled in ${took} ms`);
    assert.ok(await page.isDisabled("#cancel"));
    await shot(page, "05-cancelled.png");
});

test("a second render while one runs cancels it, visibly (Ctrl+Enter renders)", async () => {
    const page = renderPage;
    await page.click("#editor textarea");
    await page.keyboard.press("Control+Enter");
    await page.waitForFunction(() => window.tessera.job && window.tessera.job.state === "running" &&
                                     window.tessera.job.tilesDone > 0, null, {timeout: ms(60000)});
    const first = await pageJob(page);
    await page.keyboard.press("Control+Enter");
    await page.waitForFunction((id) => window.tessera.job && window.tessera.job.id && window.tessera.job.id !== id,
                               first.id, {timeout: ms(20000)});
    await page.waitForSelector("#notice:not([hidden])");
    assert.match(await page.textContent("#notice"), /previous render was cancelled/);
    assert.equal((await jobStatus(first.id)).state, "cancelled");
    await page.waitForFunction(() => window.tessera.job.state === "running", null, {timeout: ms(30000)});
    await shot(page, "06-replaced.png");
    const second = await pageJob(page);
    await page.click("#cancel");
    await waitState(page, "cancelled", ms(15000));
    assert.equal((await jobStatus(second.id)).state, "cancelled");
});

test("an invalid scene marks the line of its JSON Pointer", async () => {
    const page = renderPage;
    const whitted = JSON.parse(fs.readFileSync(path.join(scenes, "whitted.json"), "utf8"));
    const index = whitted.objects.findIndex((o) => o.type === "sphere");
    whitted.objects[index].radius = -1;
    const text = JSON.stringify(whitted, null, 2);
    const expected = text.split("\n").findIndex((l) => l.includes('"radius": -1')) + 1;
    await setText(page, text);
    await page.click("#render");
    await page.waitForSelector("#scene-error:not([hidden])");
    const message = await page.textContent("#scene-error");
    assert.match(message, new RegExp(`/objects/${index}/radius`));
    assert.match(message, new RegExp(`Line ${expected}`));
    const m = await marks(page);
    assert.equal(m.marked, expected, "the marked line");
    assert.equal(m.markedCount, 1);
    assert.equal(m.line, expected, "the cursor's line");
    assert.ok(m.focused, "the editor has the focus");
    assert.equal(await stateOf(page), "refused");
    await shot(page, "07-invalid-scene.png");

    // A key that is missing: the object that lacks it.
    await setText(page, '{\n  "objects": [\n    {\n      "type": "sphere",\n      "center": [0, 0, 0]\n    }\n  ]\n}\n');
    await page.click("#render");
    await page.waitForFunction(() => /is required/.test(document.querySelector("#scene-error").textContent));
    assert.equal((await marks(page)).marked, 3);
    assert.equal((await marks(page)).line, 3);

    // Editing the text clears the mark.
    await page.press("#editor textarea", "End");
    await page.keyboard.type(" ");
    assert.equal((await marks(page)).markedCount, 0);
});

test("malformed JSON marks its line and column (columns counted in bytes by the server)", async () => {
    const page = renderPage;
    const text = '{\n  "image": {"width": 64 "height": 48},\n  "objects": []\n}\n';
    const server400 = await (await fetch(`${server.url}v1/render`, {method: "POST", body: text})).json();
    assert.equal(server400.error.code, "malformed_json");
    await setText(page, text);
    await page.click("#render");
    await page.waitForSelector("#scene-error:not([hidden])");
    let m = await marks(page);
    assert.equal(m.marked, server400.error.line);
    assert.deepEqual([m.line, m.column], [server400.error.line, server400.error.column]);
    assert.match(await page.textContent("#scene-error"),
                 new RegExp(`Line 2, column ${server400.error.column}: syntax error`));
    await shot(page, "08-malformed-json.png");

    // Two bytes for "é": the server's column 42 is the editor's column 41.
    const accented = '{"materials": {"café": {"diffuse": 1} "b": {}}, "objects": []}';
    await setText(page, accented);
    await page.click("#render");
    await page.waitForFunction(() => /Line 1, column 42/.test(document.querySelector("#scene-error").textContent));
    m = await marks(page);
    assert.deepEqual([m.line, m.column], [1, 41]);
});

test("a busy server's 503 is shown with its retry time, and retried", async () => {
    const page = renderPage;
    // The only render slot taken by someone else.
    const other = await (await fetch(`${server.url}v1/jobs`, {method: "POST", body: longScene()})).json();
    try {
        await setText(page, fs.readFileSync(path.join(scenes, "whitted.json"), "utf8"));
        await page.click("#render");
        await waitState(page, "busy", ms(10000));
        assert.match(await page.textContent("#status-text"), /busy: retrying in \d+ s/);
        assert.match(await page.textContent("#notice"), /retrying in \d+ s/);
        await shot(page, "09-busy.png");
        // One automatic retry; then a button.
        await page.waitForSelector("#notice button", {timeout: ms(15000)});
        assert.match(await page.textContent("#notice"), /Retry now/);
        assert.equal(await stateOf(page), "busy");
        assert.ok(await page.isHidden("#scene-error"), "not shown as an error of the scene");
    } finally {
        await fetch(`${server.url}v1/jobs/${other.id}`, {method: "DELETE"});
    }
    await page.click("#notice button");
    await waitState(page, "done", ms(30000));
});

test("the speed-against-accuracy chart, one sentence per curve", async () => {
    const page = renderPage;
    await page.click("#tab-chart");
    await page.waitForSelector("#charts svg.plot");
    const data = JSON.parse(fs.readFileSync(path.join(fixtures, "speed-accuracy.json"), "utf8"));
    const scene = data.scenes[0];
    const drawn = await page.evaluate(() => ({
        curves: document.querySelectorAll("#charts svg.plot .curve path").length,
        povray: document.querySelectorAll("#charts svg.plot .povray path").length,
        legend: [...document.querySelectorAll("#charts .legend li")].map((li) => li.textContent),
    }));
    assert.equal(drawn.curves, scene.curves.length);
    assert.equal(drawn.povray, scene.povray.length);
    for (const c of scene.curves) {
        assert.ok(drawn.legend.some((l) => l.includes(c.label) && l.includes(c.description)), c.method);
    }
    assert.ok(drawn.legend.some((l) => l.startsWith("POV-Ray")));
    assert.match(await page.textContent("#chart-meta"), /test fixture/);
    assert.equal(new URL(page.url()).hash, "#speed-accuracy");
    await shot(page, "10-chart.png", {fullPage: true});
    await page.selectOption("#metric", "p99");
    await page.waitForSelector("#charts svg.plot[aria-label^='99th']");
    await page.click("#tab-render");
    await page.close();
});

test("without benchmark data the chart tab says so", async () => {
    const empty = fs.mkdtempSync(path.join(os.tmpdir(), "tessera-e2e-charts-"));
    const bare = await startServer(["--charts-dir", empty]);
    try {
        const res = await fetch(`${bare.url}v1/charts/speed-accuracy`);
        assert.equal(res.status, 404);
        assert.equal((await res.json()).error.code, "not_found");
        const {page} = await openPage(bare.url + "#speed-accuracy");
        await page.waitForSelector(".empty-chart");
        assert.match(await page.textContent(".empty-chart"), /No benchmark data yet/);
        await shot(page, "11-chart-empty.png");
        await page.close();
    } finally {
        await stopServer(bare);
        fs.rmSync(empty, {recursive: true, force: true});
    }
});

test("works on a narrow, phone-sized window", async () => {
    const {page, log} = await openPage(server.url, kPhone);
    const widths = await page.evaluate(() => ({
        scroll: document.documentElement.scrollWidth, view: document.documentElement.clientWidth,
    }));
    assert.ok(widths.scroll <= widths.view, `no sideways scrolling: ${JSON.stringify(widths)}`);
    // Editor above the image, both full width.
    const editorBox = await page.locator("#editor").boundingBox();
    const stageBox = await page.locator("#stage").boundingBox();
    assert.ok(stageBox.y > editorBox.y + editorBox.height, "stacked");
    assert.ok(editorBox.width > kPhone.width * 0.8);
    // A value typed into a control, then a tap on Render: the render has it.
    await page.fill("#k-samples", "2");
    await page.click("#render");
    await waitState(page, "done", ms(30000));
    assert.equal(JSON.parse(await page.evaluate(() => window.tessera.job.text)).render.samples, 2);
    assert.equal(JSON.parse(await textOf(page)).render.samples, 2);
    await page.waitForSelector("#final:not([hidden])");
    await shot(page, "12-phone.png", {fullPage: true});
    assert.deepEqual(log.errors, []);
    await page.close();
});

test("a server with --token-file: the page asks for the token, again when wrong, and keeps it", async () => {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), "tessera-e2e-tokens-"));
    const token = "e2e-Token_0123456789";
    fs.writeFileSync(path.join(dir, "tokens"), `# the browser test's token\n${token}\n`);
    const guarded = await startServer(["--token-file", path.join(dir, "tokens")]);
    const page = await browser.newPage();
    try {
        page.setDefaultTimeout(ms(30000));
        const requests = [];
        page.on("request", (r) => requests.push({url: r.url(), auth: r.headers()["authorization"]}));
        page.on("pageerror", (e) => pageErrors.push(e.message));
        page.on("console", (m) => {
            if (/Content Security Policy|Refused to/i.test(m.text())) policyViolations.push(m.text());
        });
        const api = await fetch(`${guarded.url}v1/examples`);
        assert.equal(api.status, 401);
        assert.equal(api.headers.get("www-authenticate"), "Bearer");
        assert.equal((await api.json()).error.code, "unauthorized");

        // The page's files come without a token; its first API call asks for one.
        await page.goto(guarded.url);
        await page.waitForSelector("#token-dialog[open]");
        assert.match(await page.textContent("#token-message"), /needs a token/);
        assert.ok(await page.evaluate(() => document.activeElement.id === "token-input"), "focus in the field");
        await shot(page, "13-token-asked.png");

        // A wrong token: asked again, saying so.
        await page.fill("#token-input", "not-the-token");
        await page.press("#token-input", "Enter");
        await page.waitForFunction(() => /refused/.test(document.querySelector("#token-message").textContent));
        assert.ok(await page.isVisible("#token-dialog[open]"));
        assert.equal(await page.getAttribute("#token-input", "aria-invalid"), "true");
        await shot(page, "14-token-refused.png");

        await page.fill("#token-input", token);
        await page.click("#token-form button[type=submit]");
        await page.waitForFunction(() => document.querySelector("#editor textarea").value.length > 0);
        assert.ok(await page.isHidden("#token-dialog"), "the dialog is gone");
        assert.equal(await page.evaluate(() => sessionStorage.getItem("tessera.token.v1")), token);

        // A render: its tiles come through the fetch-based event stream, with the token.
        await page.selectOption("#example", "soft-shadows");
        await page.waitForFunction(() => document.querySelector("#editor textarea").value.includes('"rect"'));
        await setKnob(page, "#k-depth", 3);
        await page.click("#render");
        await page.waitForFunction(() => {
            const j = window.tessera.job;
            return j && j.active && j.tilesDone > 0;
        }, null, {timeout: ms(30000)});
        const live = await page.evaluate(() => ({
            stream: window.tessera.job.events.constructor.name, noEvents: !!window.tessera.job.noEvents,
        }));
        assert.deepEqual(live, {stream: "FetchEventSource", noEvents: false});
        await waitState(page, "done", ms(60000));
        await page.waitForSelector("#final:not([hidden])");
        const done = await pageJob(page);
        assert.equal(done.tilesDone, done.tilesTotal);
        await shot(page, "15-token-rendered.png");
        const events = requests.filter((r) => /\/v1\/jobs\/[^/]+\/events$/.test(r.url));
        assert.ok(events.length >= 1, "the events were fetched");
        assert.ok(events.every((r) => r.auth === `Bearer ${token}`), JSON.stringify(events));
        const api2 = requests.filter((r) => new URL(r.url).pathname.startsWith("/v1/"));
        assert.ok(api2.every((r) => r.auth === undefined || r.auth === `Bearer ${token}` ||
                                    r.auth === "Bearer not-the-token"));
        assert.ok(api2.filter((r) => r.auth === `Bearer ${token}`).length >= 4);

        // Reloaded in the same tab: the token is kept, nothing is asked.
        await page.reload();
        await page.waitForFunction(() => document.querySelector("#editor textarea").value.length > 0);
        assert.ok(await page.isHidden("#token-dialog"), "no question after a reload");
        assert.equal(await page.evaluate(() => sessionStorage.getItem("tessera.token.v1")), token);
        await shot(page, "16-token-reloaded.png");

        // The token is in no URL the page asked for, and not in the server's log.
        assert.ok(requests.every((r) => !r.url.includes(token)), "no token in a URL");
        assert.ok(!guarded.stderr().includes(token), "no token in the server's log");
    } finally {
        await page.close();
        await stopServer(guarded);
        fs.rmSync(dir, {recursive: true, force: true});
    }
});

// ---- Model files: an OBJ with its MTL and texture, opened in the page ----

// The model's files as a file picker gives them: names without folders.
function pickedModel(names = null) {
    return Object.entries(texturedModel())
        .map(([name, buffer]) => ({name: path.basename(name), mimeType: "application/octet-stream", buffer}))
        .filter((f) => !names || names.includes(f.name));
}

// The RGB bytes of the final image at (fx, fy), fractions of its size.
function finalPixel(page, fx, fy) {
    return page.evaluate(async ([fx, fy]) => {
        const bitmap = await createImageBitmap(window.tessera.job.finalBlob);
        const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
        const ctx = canvas.getContext("2d");
        ctx.drawImage(bitmap, 0, 0);
        const x = Math.floor(fx * bitmap.width);
        const y = Math.floor(fy * bitmap.height);
        return [...ctx.getImageData(x, y, 1, 1).data.slice(0, 3)];
    }, [fx, fy]);
}

// A point on the cube's front (+z) face in the framed view: left of the centre, below it.
const kOnFront = [0.36, 0.6];
const greenish = ([r, g, b]) => g > 1.6 * r && g > 1.6 * b;
const greyish = ([r, g, b]) => Math.max(r, g, b) - Math.min(r, g, b) <= 12;

async function renderDone(page) {
    const before = await page.evaluate(() => window.tessera.job && window.tessera.job.id);
    await page.click("#render");
    await page.waitForFunction((id) => {
        const j = window.tessera.job;
        return j && j.id && j.id !== id && !j.active;
    }, before, {timeout: ms(60000)});
    assert.equal(await stateOf(page), "done", await page.textContent("#status-text"));
    await page.waitForSelector("#final:not([hidden])");
}

let modelSceneText;  // the framed scene of the cube as the page made it

test("an OBJ with its MTL and PNG, picked together, renders textured as a job with tiles", async (t) => {
    const {page, log} = await openPage(server.url);
    const posted = [];
    page.on("request", (r) => {
        if (r.method() === "POST" && new URL(r.url()).pathname === "/v1/jobs") {
            posted.push({type: r.headers()["content-type"] || ""});
        }
    });
    await page.setInputFiles("#model-files", pickedModel());
    await page.waitForFunction(() => document.querySelector("#editor textarea").value.includes('"file": "cube.obj"'));
    // The CLI's framing, in the editor for editing; the files listed; nothing to warn about.
    const model = texturedModel();
    assert.equal(await textOf(page), framedScene(readObj(model["cube.obj"].toString()).bounds, "cube.obj"));
    assert.match(await page.textContent("#files-text"), /cube\.obj, cube\.mtl, green\.png/);
    assert.ok(await page.isHidden("#warnings"), await page.textContent("#warnings"));
    assert.match(await page.textContent("#notice"), /Opened cube\.obj \(8 vertices\)/);
    // Smaller and faster, through the controls: the scene stays editable with files.
    await setKnob(page, "#k-width", 320);
    await setKnob(page, "#k-height", 240);
    await setKnob(page, "#k-samples", 1);
    modelSceneText = await textOf(page);
    assert.equal(JSON.parse(modelSceneText).objects[1].file, "cube.obj");

    await renderDone(page);
    const job = await pageJob(page);
    assert.ok(job.tilesTotal > 1 && job.tilesDone === job.tilesTotal, JSON.stringify(job));
    assert.equal((await jobStatus(job.id)).state, "done");
    // Multipart: the scene and one part per file, named by the paths the OBJ and MTL use
    // (the server reads nothing else: the green below shows it found the PNG by that name).
    assert.match(posted.at(-1).type, /^multipart\/form-data; boundary=/);
    assert.deepEqual(await page.evaluate(() => window.tessera.job.files),
                     ["cube.obj", "materials/cube.mtl", "textures/green.png"]);
    const pixel = await finalPixel(page, ...kOnFront);
    assert.ok(greenish(pixel), `the texture's green (${kTextureRgb}) on the cube's face: got ${pixel}`);
    await shot(page, "17-model-textured.png");

    // What the server warns about (the MTL's "-s" option, not used), when it says so, is shown.
    const direct = new FormData();
    direct.append("scene", new Blob([modelSceneText], {type: "application/json"}), "scene.json");
    for (const [name, bytes] of Object.entries(model)) direct.append(name, new Blob([bytes]), name);
    const answer = await fetch(`${server.url}v1/jobs`, {method: "POST", body: direct});
    assert.equal(answer.status, 202);
    const info = await answer.json();
    let status;
    for (let i = 0; i < 200 && !["done", "failed", "cancelled"].includes((status = await jobStatus(info.id)).state); i++) {
        await new Promise((r) => setTimeout(r, 50));
    }
    const serverSays = answer.headers.get("x-tessera-warnings") || (info.warnings || status.warnings || []).length;
    if (serverSays) {
        assert.match(await page.textContent("#warnings"), /map_Kd -s/);
    } else {
        t.diagnostic("the server answers no warnings (yet): the page's warning box shows only its own");
    }
    assert.deepEqual(log.errors, []);
    await page.close();
});

test("a texture not picked is warned about, renders grey, and can be added by dropping it", async () => {
    const {page} = await openPage(server.url);
    await page.setInputFiles("#model-files", pickedModel(["cube.obj", "cube.mtl"]));
    await page.waitForSelector("#warnings:not([hidden])");
    assert.match(await page.textContent("#warnings"),
                 /textures\/green\.png, named at materials\/cube\.mtl, was not picked/);
    await setText(page, modelSceneText);
    await renderDone(page);
    // Rendered without it: the material's colour alone (white, so grey under the light).
    assert.match(await page.textContent("#warnings"), /green\.png/, "still warned after the render");
    const grey = await finalPixel(page, ...kOnFront);
    assert.ok(greyish(grey), `no texture: grey, got ${grey}`);

    // The PNG dropped on the scene pane joins the files; the scene stays as it was.
    const png = texturedModel()["textures/green.png"].toString("base64");
    const dataTransfer = await page.evaluateHandle((b64) => {
        const dt = new DataTransfer();
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        dt.items.add(new File([bytes], "green.png", {type: "image/png"}));
        return dt;
    }, png);
    await page.dispatchEvent(".scene-pane", "drop", {dataTransfer});
    await page.waitForFunction(() => /green\.png/.test(document.querySelector("#files-text").textContent));
    assert.equal(await textOf(page), modelSceneText);
    await page.waitForSelector("#warnings", {state: "hidden"});
    await renderDone(page);
    const green = await finalPixel(page, ...kOnFront);
    assert.ok(greenish(green), `texture dropped in: green, got ${green}`);

    // Files forgotten: the server refuses the scene, at the key that names the model.
    await page.click("#files-clear");
    assert.ok(await page.isHidden("#files-clear"));
    assert.match(await page.textContent("#files-text"), /picked together or dropped here/);
    await page.click("#render");
    await page.waitForSelector("#scene-error:not([hidden])");
    assert.match(await page.textContent("#scene-error"), /cube\.obj/);
    const expected = modelSceneText.split("\n").findIndex((l) => l.includes('"file": "cube.obj"')) + 1;
    assert.equal((await marks(page)).marked, expected);
    assert.match(await page.textContent("#warnings"), /cube\.obj, named at \/objects\/1\/file, was not picked/);
    await shot(page, "18-model-missing.png");
    await page.close();
});

test("examples/render_job.py sends a scene's files as multipart", async () => {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), "tessera-e2e-python-"));
    try {
        writeTexturedModel(path.join(dir, "model"));
        const scene = JSON.parse(modelSceneText);
        scene.objects[1].file = "model/cube.obj";
        fs.writeFileSync(path.join(dir, "scene.json"), JSON.stringify(scene));
        const out = path.join(dir, "out.png");
        const run = await new Promise((resolve) => {
            const p = spawn("python3", [path.join(repo, "examples", "render_job.py"), path.join(dir, "scene.json"), out,
                                        "--server", server.url], {stdio: ["ignore", "ignore", "pipe"]});
            let stderr = "";
            p.stderr.on("data", (d) => (stderr += d));
            p.on("exit", (code) => resolve({code, stderr}));
        });
        assert.equal(run.code, 0, run.stderr);
        assert.match(run.stderr, /sending 3 file\(s\) with the scene: model\/cube\.obj, model\/materials\/cube\.mtl, model\/textures\/green\.png/);
        // The same scene and files as the page's render: the same bytes as /v1/render gives.
        const form = new FormData();
        form.append("scene", new Blob([JSON.stringify(scene)], {type: "application/json"}), "scene.json");
        for (const [name, bytes] of Object.entries(texturedModel())) form.append(`model/${name}`, new Blob([bytes]), name);
        const direct = await fetch(`${server.url}v1/render`, {method: "POST", body: form});
        assert.equal(direct.status, 200);
        assert.ok(Buffer.from(await direct.arrayBuffer()).equals(fs.readFileSync(out)), "the same PNG");
    } finally {
        fs.rmSync(dir, {recursive: true, force: true});
    }
});

test("no script error and nothing refused by the page's policy, on any page", () => {
    assert.deepEqual(pageErrors, []);
    assert.deepEqual(policyViolations, []);
});
