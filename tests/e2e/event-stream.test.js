// The page's fetch-based event stream (server/web/event-stream.js) under Node: the
// text/event-stream format as EventSource parses it, and EventSource's reconnection with
// Last-Event-ID, over a fake fetch.
import assert from "node:assert/strict";
import {test} from "node:test";
import {CLOSED, EventStreamParser, FetchEventSource, OPEN} from "../../server/web/event-stream.js";

function parse(pieces) {
    const events = [];
    const retries = [];
    const p = new EventStreamParser({onEvent: (e) => events.push(e), onRetry: (ms) => retries.push(ms)});
    for (const piece of pieces) p.push(piece);
    return {events, retries, parser: p};
}

test("the server's own events: id, event and JSON data", () => {
    const {events} = parse(['id: 1\nevent: tile\ndata: {"h":32,"w":32,"x":0,"y":0}\n\n',
                            'id: 13\nevent: done\ndata: {"state":"done"}\n\n']);
    assert.deepEqual(events, [
        {type: "tile", data: '{"h":32,"w":32,"x":0,"y":0}', id: "1"},
        {type: "done", data: '{"state":"done"}', id: "13"},
    ]);
});

test("any cut of the text gives the same events, whatever the line ends", () => {
    const text = "\ufeff: keep-alive\r\nid: 7\r\nevent: tile\rdata: a\ndata:b\r\n\r\n" +
                 "data\n\nevent: x\ndata:  two spaces\n\n";
    const whole = parse([text]).events;
    assert.deepEqual(whole, [
        {type: "tile", data: "a\nb", id: "7"},
        {type: "message", data: "", id: "7"},
        {type: "x", data: " two spaces", id: "7"},
    ]);
    for (let cut = 0; cut <= text.length; cut++) {
        assert.deepEqual(parse([text.slice(0, cut), text.slice(cut)]).events, whole, `cut at ${cut}`);
    }
    assert.deepEqual(parse([...text]).events, whole, "one character at a time");
});

test("comments, unknown fields, empty data and a last unfinished event dispatch nothing", () => {
    const {events, parser} = parse([": hello\nfoo: bar\nevent: tile\n\nid: 5\n\ndata: cut off\nid: 9"]);
    assert.deepEqual(events, []);
    assert.equal(parser.lastEventId, "5", "an id ended by a blank line counts; an unfinished one not");
});

test("retry takes digits only; an id with NUL is ignored", () => {
    const {events, retries} = parse(["retry: 1500\nretry: 1.5\nretry: x\nid: a\0b\ndata: d\n\n"]);
    assert.deepEqual(retries, [1500]);
    assert.deepEqual(events, [{type: "message", data: "d", id: ""}]);
});

// A fetch whose answers are given in turn: each a status, a type and the stream's pieces
// (an Error piece drops the connection there).
function fakeFetch(answers) {
    const calls = [];
    const fetch = async (url, init) => {
        calls.push({url, headers: {...init.headers}});
        const a = answers.shift();
        if (!a) return new Promise(() => {});  // never answers
        if (a instanceof Error) throw a;
        const enc = new TextEncoder();
        const body = new ReadableStream({
            async pull(controller) {
                const piece = a.pieces.shift();
                if (piece === undefined) return controller.close();
                if (piece instanceof Error) return controller.error(piece);
                controller.enqueue(enc.encode(piece));
            },
        });
        return new Response(a.status === 204 ? null : body,
                            {status: a.status || 200, headers: {"Content-Type": a.type || "text/event-stream"}});
    };
    return {fetch, calls};
}

const until = async (check, ms = 2000) => {
    const end = Date.now() + ms;
    while (!check()) {
        if (Date.now() > end) throw new Error("timed out");
        await new Promise((r) => setTimeout(r, 5));
    }
};

test("a dropped stream reconnects after retry ms with Last-Event-ID, and a 204 ends it", async () => {
    const {fetch, calls} = fakeFetch([
        {pieces: ["retry: 10\nid: 1\nevent: tile\ndata: {}\n\nid: 2\nevent: ti", new Error("reset")]},
        new Error("refused"),
        {pieces: ["id: 2\nevent: tile\ndata: {}\n\n"]},  // ends normally: reconnect again
        {status: 204},
    ]);
    const events = [];
    const errors = [];
    const source = new FetchEventSource("/v1/jobs/j/events", {
        fetch, onEvent: (e) => events.push(e), onError: (e) => errors.push(e), retryMs: 5000,
    });
    await until(() => source.readyState === CLOSED);
    assert.deepEqual(events.map((e) => e.id), ["1", "2"]);
    assert.deepEqual(calls.map((c) => c.headers["Last-Event-ID"]), [undefined, "1", "1", "2"]);
    assert.ok(calls.every((c) => c.url === "/v1/jobs/j/events" && c.headers.Accept === "text/event-stream"));
    assert.deepEqual(errors.at(-1), {closed: true, status: 204});
    assert.equal(errors.filter((e) => !e.closed).length, 3);
});

test("an answer that is not an event stream closes it, as EventSource does", async () => {
    const {fetch, calls} = fakeFetch([{status: 503, type: "application/json", pieces: ["{}"]}]);
    const errors = [];
    const source = new FetchEventSource("/e", {fetch, onEvent: () => {}, onError: (e) => errors.push(e)});
    await until(() => source.readyState === CLOSED);
    assert.deepEqual(errors, [{closed: true, status: 503}]);
    await new Promise((r) => setTimeout(r, 50));
    assert.equal(calls.length, 1, "no reconnection");
});

test("close() stops it at once, open or waiting to reconnect", async () => {
    const {fetch, calls} = fakeFetch([{pieces: ["data: x\n\n"]}]);
    const events = [];
    let opened = false;
    const source = new FetchEventSource("/e", {
        fetch, onEvent: (e) => events.push(e), onOpen: () => (opened = true), retryMs: 60_000,
    });
    await until(() => events.length === 1);
    assert.ok(opened);
    await until(() => source.readyState !== OPEN);  // the stream ended: waiting a minute
    source.close();
    await source.done;  // no minute passes
    assert.equal(source.readyState, CLOSED);
    assert.equal(calls.length, 1);
});
