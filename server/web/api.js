// The page's one way to the HTTP API: fetch with the server's token (auth.js), the token asked
// for in the page's own dialog (index.html's #token-dialog), never in a URL.
import {makeApiFetch} from "./auth.js";

const $ = (id) => document.getElementById(id);

function sessionStore() {
    try {
        return window.sessionStorage;
    } catch {
        return {getItem: () => null, setItem() {}, removeItem() {}};
    }
}

// Opens the dialog and resolves to the token typed, or null (Cancel, Esc).
function askToken(reason) {
    const dialog = $("token-dialog");
    const form = $("token-form");
    const input = $("token-input");
    const message = $("token-message");
    message.textContent = reason === "refused"
        ? "The server refused that token. Check it and type it again."
        : "This server needs a token to render. Ask whoever runs it.";
    message.className = reason === "refused" ? "token-message warn" : "token-message";
    input.value = "";
    input.setAttribute("aria-invalid", String(reason === "refused"));
    return new Promise((resolve) => {
        const finish = (token) => {
            form.removeEventListener("submit", submit);
            dialog.removeEventListener("cancel", cancel);
            $("token-cancel").removeEventListener("click", cancel);
            if (dialog.open) dialog.close();
            input.value = "";
            resolve(token);
        };
        const submit = (e) => {
            e.preventDefault();
            const token = input.value.trim();
            if (!/^[\x21-\x7e]+$/.test(token)) {
                message.textContent = "A token is printable characters without spaces.";
                message.className = "token-message warn";
                input.setAttribute("aria-invalid", "true");
                input.focus();
                return;
            }
            finish(token);
        };
        const cancel = (e) => {
            e.preventDefault();
            finish(null);
        };
        form.addEventListener("submit", submit);
        dialog.addEventListener("cancel", cancel);
        $("token-cancel").addEventListener("click", cancel);
        if (!dialog.open) dialog.showModal();
        input.focus();
    });
}

export const apiFetch = makeApiFetch({fetch: (url, init) => fetch(url, init), storage: sessionStore(), ask: askToken});

// For the requests that cannot wait for a question (a keepalive DELETE as the page goes).
export {withToken} from "./auth.js";
