// The token of a server started with --token-file: kept in sessionStorage (this tab only, gone
// when it closes), sent as "Authorization: Bearer TOKEN" on every request, asked for on the
// first 401 and again when the server refuses it. Pure: the page gives it fetch, the storage
// and the way to ask (api.js), the tests give it fakes.

export const kTokenKey = "tessera.token.v1";

// `init` with the token's header added (a copy; the caller's headers are kept).
export function withToken(init = {}, token = "") {
    if (!token) return init;
    const headers = new Headers(init.headers || {});
    headers.set("Authorization", `Bearer ${token}`);
    return {...init, headers};
}

// A fetch(url, init) that sends the stored token and, on a 401, asks for one (ask(reason)
// resolves to the token typed, or null when the person gives up; reason is "needed" or
// "refused") and sends the request again. Requests that meet a 401 at once share one question.
// Given up: the 401 answer itself is returned, for the caller to show.
export function makeApiFetch({fetch, storage, ask}) {
    let asking = null;  // the question on screen, if any
    const load = () => {
        try {
            return storage.getItem(kTokenKey) || "";
        } catch {
            return "";  // storage off: the token lives as long as the question's answer
        }
    };
    let memory = load();
    const get = () => load() || memory;
    const set = (token) => {
        memory = token;
        try {
            if (token) storage.setItem(kTokenKey, token);
            else storage.removeItem(kTokenKey);
        } catch {
            // Kept in memory only.
        }
    };
    async function apiFetch(url, init = {}) {
        for (;;) {
            const sent = get();
            const res = await fetch(url, withToken(init, sent));
            if (res.status !== 401) return res;
            // Another request got a new token meanwhile: use it.
            if (get() !== sent) continue;
            if (!asking) {
                if (sent) set("");
                asking = Promise.resolve(ask(sent ? "refused" : "needed")).finally(() => (asking = null));
            }
            const token = await asking;
            if (!token) return res;
            if (get() !== token) set(token);
        }
    }
    apiFetch.token = get;  // for a request that cannot wait for a question
    return apiFetch;
}
