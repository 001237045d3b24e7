// The page's token handling (server/web/auth.js) under Node, over fakes of fetch, the storage
// and the dialog: asked on the first 401, asked again when refused, kept, shared by requests.
import assert from "node:assert/strict";
import {test} from "node:test";
import {kTokenKey, makeApiFetch, withToken} from "../../server/web/auth.js";

function memoryStorage() {
    const m = new Map();
    return {getItem: (k) => (m.has(k) ? m.get(k) : null), setItem: (k, v) => m.set(k, String(v)),
            removeItem: (k) => m.delete(k), map: m};
}

// A server that takes "Bearer good" and answers 401 otherwise; it records what it got.
function server() {
    const seen = [];
    const fetch = async (url, init = {}) => {
        const auth = new Headers(init.headers || {}).get("Authorization");
        seen.push({url, auth, body: init.body});
        await new Promise((r) => setTimeout(r, 1));
        if (auth === "Bearer good") return new Response("{}", {status: 200});
        return new Response('{"error": {"code": "unauthorized", "message": "no"}}',
                            {status: 401, headers: {"WWW-Authenticate": "Bearer"}});
    };
    return {fetch, seen};
}

test("the first 401 asks, a refused token asks again, the right one is kept and sent", async () => {
    const s = server();
    const storage = memoryStorage();
    const asked = [];
    const answers = ["bad", "good"];
    const apiFetch = makeApiFetch({fetch: s.fetch, storage, ask: async (why) => (asked.push(why), answers.shift())});
    const res = await apiFetch("/v1/jobs", {method: "POST", headers: {"Content-Type": "application/json"}, body: "{}"});
    assert.equal(res.status, 200);
    assert.deepEqual(asked, ["needed", "refused"]);
    assert.deepEqual(s.seen.map((r) => r.auth), [null, "Bearer bad", "Bearer good"]);
    assert.ok(s.seen.every((r) => r.body === "{}" && r.url === "/v1/jobs"), "the same request again");
    assert.equal(storage.getItem(kTokenKey), "good");
    // Kept: the next request (or a page reloaded in this tab) sends it without asking.
    const again = makeApiFetch({fetch: s.fetch, storage, ask: async () => assert.fail("asked")});
    assert.equal((await again("/v1/examples")).status, 200);
    assert.equal(s.seen.at(-1).auth, "Bearer good");
});

test("requests that meet a 401 together share one question", async () => {
    const s = server();
    let questions = 0;
    const apiFetch = makeApiFetch({
        fetch: s.fetch, storage: memoryStorage(),
        ask: async () => (questions++, new Promise((r) => setTimeout(() => r("good"), 20))),
    });
    const all = await Promise.all([apiFetch("/a"), apiFetch("/b"), apiFetch("/c")]);
    assert.deepEqual(all.map((r) => r.status), [200, 200, 200]);
    assert.equal(questions, 1);
});

test("giving up returns the 401, and forgets a refused token", async () => {
    const s = server();
    const storage = memoryStorage();
    storage.setItem(kTokenKey, "stale");
    const apiFetch = makeApiFetch({fetch: s.fetch, storage, ask: async () => null});
    const res = await apiFetch("/v1/examples");
    assert.equal(res.status, 401);
    assert.equal(storage.getItem(kTokenKey), null);
    assert.equal(s.seen.length, 1);
});

test("withToken adds the header and keeps the others; storage that throws still works", async () => {
    const init = withToken({headers: {"Content-Type": "text/plain"}, method: "DELETE"}, "t0k");
    assert.equal(init.method, "DELETE");
    assert.equal(init.headers.get("Authorization"), "Bearer t0k");
    assert.equal(init.headers.get("Content-Type"), "text/plain");
    assert.deepEqual(withToken({method: "GET"}, ""), {method: "GET"});
    const s = server();
    const broken = {getItem() { throw new Error("off"); }, setItem() { throw new Error("off"); },
                    removeItem() { throw new Error("off"); }};
    let asked = 0;
    const apiFetch = makeApiFetch({fetch: s.fetch, storage: broken, ask: async () => (asked++, "good")});
    assert.equal((await apiFetch("/a")).status, 200);
    assert.equal((await apiFetch("/b")).status, 200);
    assert.equal(asked, 1, "kept in memory");
    assert.equal(apiFetch.token(), "good");
});
