// Server-sent events over fetch(): EventSource cannot send an Authorization header, and a
// token in the URL would land in access logs and the browser's history. So the page reads
// text/event-stream itself, as the HTML standard's EventSource does: the same fields, comments
// and line ends, and reconnection after `retry` ms with Last-Event-ID.

// Parses text/event-stream text as it arrives, in pieces cut anywhere; calls
// onEvent({type, data, id}) for each event, onRetry(ms) for a valid retry field.
export class EventStreamParser {
    constructor({onEvent, onRetry = () => {}}) {
        this.onEvent = onEvent;
        this.onRetry = onRetry;
        this.buffer = "";
        this.started = false;    // a byte-order mark is dropped once, at the start
        this.afterCR = false;    // the last piece ended in "\r": a "\n" next is the same line end
        this.type = "";
        this.data = "";
        this.idBuffer = "";      // the last id field; kept across events, as EventSource keeps it
        this.lastEventId = "";   // the id buffer as of the last blank line (what reconnects send)
    }

    push(text) {
        if (!this.started && text.length > 0) {
            this.started = true;
            if (text.charCodeAt(0) === 0xfeff) text = text.slice(1);
        }
        if (this.afterCR && text.startsWith("\n")) text = text.slice(1);
        this.afterCR = false;
        this.buffer += text;
        let start = 0;
        for (;;) {
            const cr = this.buffer.indexOf("\r", start);
            const lf = this.buffer.indexOf("\n", start);
            if (cr < 0 && lf < 0) break;
            const end = cr < 0 ? lf : lf < 0 ? cr : Math.min(cr, lf);
            this.line(this.buffer.slice(start, end));
            if (this.buffer[end] === "\r") {
                if (end + 1 === this.buffer.length) {
                    this.afterCR = true;
                    start = end + 1;
                    break;
                }
                start = this.buffer[end + 1] === "\n" ? end + 2 : end + 1;
            } else {
                start = end + 1;
            }
        }
        this.buffer = this.buffer.slice(start);
    }

    line(line) {
        if (line === "") return this.dispatch();
        if (line.startsWith(":")) return;  // a comment (the server's keep-alive)
        const colon = line.indexOf(":");
        const field = colon < 0 ? line : line.slice(0, colon);
        let value = colon < 0 ? "" : line.slice(colon + 1);
        if (value.startsWith(" ")) value = value.slice(1);
        if (field === "event") {
            this.type = value;
        } else if (field === "data") {
            this.data += value + "\n";
        } else if (field === "id") {
            if (!value.includes("\0")) this.idBuffer = value;
        } else if (field === "retry") {
            if (/^[0-9]+$/.test(value)) this.onRetry(Number(value));
        }
    }

    dispatch() {
        this.lastEventId = this.idBuffer;
        const type = this.type || "message";
        const data = this.data;
        this.type = "";
        this.data = "";
        if (data === "") return;
        this.onEvent({type, data: data.slice(0, -1), id: this.lastEventId});
    }
}

export const CONNECTING = 0;
export const OPEN = 1;
export const CLOSED = 2;

// EventSource's behaviour over a fetch function (the page's, which sends the token): connects,
// parses, reconnects after a dropped or ended stream with Last-Event-ID; gives up (CLOSED) on
// an answer that is not 200 text/event-stream, a 204 included, as EventSource does.
export class FetchEventSource {
    constructor(url, {fetch, onEvent, onOpen = () => {}, onError = () => {}, retryMs = 3000}) {
        this.url = url;
        this.fetch = fetch;
        this.onEvent = onEvent;
        this.onOpen = onOpen;
        this.onError = onError;
        this.retryMs = retryMs;
        this.readyState = CONNECTING;
        this.lastEventId = "";
        this.controller = null;
        this.wake = null;  // ends the wait before a reconnection, on close()
        this.done = this.run();
    }

    close() {
        this.readyState = CLOSED;
        this.controller?.abort();
        this.wake?.();
    }

    async run() {
        while (this.readyState !== CLOSED) {
            this.controller = new AbortController();
            let res;
            try {
                const headers = {Accept: "text/event-stream"};
                if (this.lastEventId) headers["Last-Event-ID"] = this.lastEventId;
                res = await this.fetch(this.url, {headers, cache: "no-store", signal: this.controller.signal});
            } catch {
                if (this.readyState === CLOSED) return;
                await this.reconnectLater();
                continue;
            }
            if (this.readyState === CLOSED) return;
            const type = res.headers.get("Content-Type") || "";
            if (res.status !== 200 || !/^text\/event-stream\b/i.test(type) || !res.body) {
                res.body?.cancel().catch(() => {});
                this.readyState = CLOSED;
                this.onError({closed: true, status: res.status});
                return;
            }
            this.readyState = OPEN;
            this.onOpen();
            const parser = new EventStreamParser({
                onEvent: (e) => {
                    this.lastEventId = e.id;
                    if (this.readyState !== CLOSED) this.onEvent(e);
                },
                onRetry: (ms) => (this.retryMs = ms),
            });
            parser.idBuffer = parser.lastEventId = this.lastEventId;
            const reader = res.body.getReader();
            const decoder = new TextDecoder();
            try {
                for (;;) {
                    const {done, value} = await reader.read();
                    if (done) break;
                    parser.push(decoder.decode(value, {stream: true}));
                    if (this.readyState === CLOSED) break;
                }
            } catch {
                // Dropped: reconnect below, unless closed.
            }
            // An id ended by a blank line counts for the next connection, even without data.
            this.lastEventId = parser.lastEventId;
            if (this.readyState === CLOSED) {
                reader.cancel().catch(() => {});
                return;
            }
            await this.reconnectLater();
        }
    }

    async reconnectLater() {
        this.readyState = CONNECTING;
        this.onError({closed: false});
        await new Promise((resolve) => {
            const timer = setTimeout(resolve, this.retryMs);
            this.wake = () => {
                clearTimeout(timer);
                resolve();
            };
        });
        this.wake = null;
    }
}
