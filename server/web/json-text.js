// The scene text as JSON *with places*: a parser that never throws and records, for every
// value, where it is in the text and its JSON Pointer; so that the server's errors (a JSON
// Pointer, or a line and a column counted in bytes) can be put back where they belong, the
// controls can edit one value of the text without touching the rest, and the text can be
// formatted without rounding a single number (every scalar keeps its own spelling).
// Values also know their object or array (`parent`) and, as members, their key (`member`).
// No DOM here: the browser tests also run this module under Node.

// ---- Parsing ----

// A value of the text: {type: "object"|"array"|"string"|"number"|"literal", start, end (the
// offsets of its first character and just past its last), pointer, raw (scalars: the text as
// written), members (objects: [{key, keyStart, keyEnd, value}]), items (arrays)}. A value the
// parser gave up inside has end === -1.
//
// parseJson(text) -> {root, error, byPointer}
//   root: the top value (null when the text has none)
//   error: null, or {offset, message} where the text stops being JSON
//   byPointer: Map from JSON Pointer to the value; a repeated key maps to its last occurrence
//   (the one a "duplicate key" error is about).
export function parseJson(text) {
    const byPointer = new Map();
    let i = 0;
    let error = null;
    const fail = (offset, message) => {
        if (!error) error = {offset, message};
        return null;
    };
    const skip = () => {
        while (i < text.length) {
            const c = text.charCodeAt(i);
            if (c === 0x20 || c === 0x0a || c === 0x0d || c === 0x09) i++;
            else break;
        }
    };

    const string = () => {
        // At the opening quote.
        const start = i++;
        while (i < text.length) {
            const c = text[i];
            if (c === '"') {
                i++;
                return {start, end: i};
            }
            if (c === "\\") {
                const e = text[i + 1];
                if (e === "u") {
                    if (!/^[0-9a-fA-F]{4}$/.test(text.slice(i + 2, i + 6))) {
                        return fail(i, "invalid \\u escape in a string");
                    }
                    i += 6;
                } else if (e !== undefined && '"\\/bfnrt'.includes(e)) {
                    i += 2;
                } else {
                    return fail(i, "invalid escape in a string");
                }
                continue;
            }
            if (text.charCodeAt(i) < 0x20) return fail(i, "control character in a string");
            i++;
        }
        return fail(i, "unterminated string");
    };

    const value = (pointer) => {
        skip();
        if (i >= text.length) return fail(i, "unexpected end of the text: a value is missing");
        const c = text[i];
        const start = i;
        if (c === "{") return object(pointer);
        if (c === "[") return array(pointer);
        if (c === '"') {
            const s = string();
            if (!s) return null;
            return record(pointer, {type: "string", start, end: s.end, raw: text.slice(start, s.end)});
        }
        const number = /-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?/y;
        number.lastIndex = i;
        if (c === "-" || (c >= "0" && c <= "9")) {
            const m = number.exec(text);
            if (!m) return fail(i, "malformed number");
            i += m[0].length;
            return record(pointer, {type: "number", start, end: i, raw: m[0]});
        }
        for (const word of ["true", "false", "null"]) {
            if (text.startsWith(word, i)) {
                i += word.length;
                return record(pointer, {type: "literal", start, end: i, raw: word});
            }
        }
        return fail(i, `unexpected character ${JSON.stringify(c)}: a value is expected`);
    };

    const record = (pointer, node) => {
        node.pointer = pointer;
        byPointer.set(pointer, node);
        return node;
    };

    const object = (pointer) => {
        const node = record(pointer, {type: "object", start: i, end: -1, members: []});
        i++;
        skip();
        if (text[i] === "}") {
            node.end = ++i;
            return node;
        }
        for (;;) {
            skip();
            if (text[i] !== '"') return fail(i, "a key (a string in double quotes) is expected");
            const k = string();
            if (!k) return null;
            let key;
            try {
                key = JSON.parse(text.slice(k.start, k.end));
            } catch {
                return fail(k.start, "malformed key");
            }
            skip();
            if (text[i] !== ":") return fail(i, "':' is expected after a key");
            i++;
            const member = {key, keyStart: k.start, keyEnd: k.end, value: null};
            node.members.push(member);
            member.value = value(pointer + "/" + escapeToken(key));
            if (!member.value) return null;
            member.value.member = member;
            member.value.parent = node;
            skip();
            if (text[i] === ",") {
                i++;
                continue;
            }
            if (text[i] === "}") {
                node.end = ++i;
                return node;
            }
            return fail(i, "',' or '}' is expected");
        }
    };

    const array = (pointer) => {
        const node = record(pointer, {type: "array", start: i, end: -1, items: []});
        i++;
        skip();
        if (text[i] === "]") {
            node.end = ++i;
            return node;
        }
        for (;;) {
            const item = value(pointer + "/" + node.items.length);
            if (!item) return null;
            item.parent = node;
            node.items.push(item);
            skip();
            if (text[i] === ",") {
                i++;
                continue;
            }
            if (text[i] === "]") {
                node.end = ++i;
                return node;
            }
            return fail(i, "',' or ']' is expected");
        }
    };

    const root = value("");
    if (root && !error) {
        skip();
        if (i < text.length) fail(i, "text after the end of the JSON value");
    }
    return {root: byPointer.get("") || null, error, byPointer};
}

export function escapeToken(key) {
    return key.replace(/~/g, "~0").replace(/\//g, "~1");
}

export function pointerTokens(pointer) {
    if (pointer === "") return [];
    return pointer
        .slice(1)
        .split("/")
        .map((t) => t.replace(/~1/g, "/").replace(/~0/g, "~"));
}

// ---- Places ----

// Where a JSON Pointer is in the text: {offset, exact}. A value that is there: the start of
// its key when it is an object member (the line that names it), else its own start. A value
// that is not (a missing key, an index past the end): the object or array that lacks it, and
// exact is false. An empty text or one with no value: offset 0.
export function locatePointer(parsed, pointer) {
    let node = parsed.root;
    if (!node) return {offset: 0, exact: false, node: null};
    let exact = true;
    let path = "";
    for (const token of pointerTokens(pointer)) {
        const next = path + "/" + escapeToken(token);
        const child = parsed.byPointer.get(next);
        if (!child) {
            exact = false;
            break;
        }
        node = child;
        path = next;
    }
    const offset = node.member ? node.member.keyStart : node.start;
    return {offset, exact, node};
}

// 1-based line and column (in UTF-16 units, as the editor counts) of an offset.
export function lineColumnOf(text, offset) {
    let line = 1;
    let lineStart = 0;
    for (let k = text.indexOf("\n"); k !== -1 && k < offset; k = text.indexOf("\n", k + 1)) {
        line++;
        lineStart = k + 1;
    }
    return {line, column: offset - lineStart + 1};
}

// The offset of a 1-based line and a column counted in bytes of UTF-8 (as the server counts),
// clamped into the line. Column 1 past the last line's end is the end of the text.
export function offsetOfLineByteColumn(text, line, byteColumn) {
    let start = 0;
    for (let l = 1; l < line; l++) {
        const k = text.indexOf("\n", start);
        if (k === -1) return text.length;
        start = k + 1;
    }
    let end = text.indexOf("\n", start);
    if (end === -1) end = text.length;
    let bytes = 1;
    let k = start;
    while (k < end && bytes < byteColumn) {
        const code = text.codePointAt(k);
        bytes += code < 0x80 ? 1 : code < 0x800 ? 2 : code < 0x10000 ? 3 : 4;
        k += code >= 0x10000 ? 2 : 1;
    }
    return k;
}

// ---- Values ----

// The JavaScript value of a parsed node (scalars only need JSON.parse of their own text).
export function nodeValue(node) {
    if (!node || node.end === -1) return undefined;
    if (node.type === "object") {
        const o = {};
        for (const m of node.members) o[m.key] = nodeValue(m.value);
        return o;
    }
    if (node.type === "array") return node.items.map(nodeValue);
    return JSON.parse(node.raw);
}

// The value at a pointer, or undefined when it is not there.
export function valueAt(parsed, pointer) {
    return nodeValue(parsed.byPointer.get(pointer));
}

// ---- Formatting ----

const kWidth = 96;  // an array of scalars stays on one line up to this column

// The text formatted with two-space indentation in the style of the repository's scenes:
// objects one member a line, arrays of numbers on one line ([0, 1, -6]), arrays of such
// arrays one array a line. Numbers and strings keep their spelling. Null when the text is not
// JSON.
export function formatJson(text) {
    const parsed = parseJson(text);
    if (parsed.error || !parsed.root) return null;
    return formatNode(parsed.root, "") + "\n";
}

function isScalar(node) {
    return node.type !== "object" && node.type !== "array";
}

function inline(node) {
    if (isScalar(node)) return node.raw;
    if (node.type === "array") return "[" + node.items.map(inline).join(", ") + "]";
    return "{" + node.members.map((m) => `${JSON.stringify(m.key)}: ${inline(m.value)}`).join(", ") + "}";
}

function formatNode(node, indent) {
    if (isScalar(node)) return node.raw;
    const inner = indent + "  ";
    if (node.type === "object") {
        if (node.members.length === 0) return "{}";
        const lines = node.members.map(
            (m) => inner + JSON.stringify(m.key) + ": " + formatNode(m.value, inner));
        return "{\n" + lines.join(",\n") + "\n" + indent + "}";
    }
    if (node.items.length === 0) return "[]";
    if (node.items.every(isScalar)) {
        const one = inline(node);
        if (indent.length + 24 + one.length <= kWidth) return one;
    }
    const lines = node.items.map((item) => {
        const flat = item.type === "array" && item.items.every(isScalar);
        return inner + (flat ? inline(item) : formatNode(item, inner));
    });
    return "[\n" + lines.join(",\n") + "\n" + indent + "]";
}

// A JavaScript value as formatted text at `indent` (for values the controls insert), or on
// one line when `indent` is null (into text that is written on one line).
export function formatValue(value, indent = "") {
    const node = parseJson(JSON.stringify(value)).root;
    return indent === null ? inline(node) : formatNode(node, indent);
}

// ---- Editing ----

// The keys of the scene in the order of the format, by the pointer of their object: a key the
// controls add goes before the first key that the format puts after it. Empty (a new key goes
// last) until setKeyOrder() is given the format's defaults.
let kOrder = {};

// Takes the order from `scene`, an object whose keys are in the format's order at every level:
// the "scene" of the server's defaults (GET /v1/scene-defaults).
export function setKeyOrder(scene) {
    const order = {};
    const walk = (value, pointer) => {
        if (!value || typeof value !== "object" || Array.isArray(value)) return;
        order[pointer] = Object.keys(value);
        for (const key of order[pointer]) walk(value[key], pointer + "/" + escapeToken(key));
    };
    walk(scene, "");
    kOrder = order;
}

function lineStartOf(text, offset) {
    return text.lastIndexOf("\n", offset - 1) + 1;
}

function indentAt(text, offset) {
    const start = lineStartOf(text, offset);
    return /^[ \t]*/.exec(text.slice(start, offset))[0];
}

// Is this node the first thing on its line (so that a new line at its indentation fits)?
function startsLine(text, offset) {
    return /^[ \t]*$/.test(text.slice(lineStartOf(text, offset), offset));
}

// One change of the text that sets the value at `pointer` (an object member; its parents are
// created as needed) to `value`, or removes it when `value` is undefined. The rest of the text
// is left as it was. Returns {from, to, insert}, or null when nothing needs to change, or
// throws when the text is not a JSON object.
export function editAt(text, pointer, value) {
    const parsed = parseJson(text);
    if (parsed.error || !parsed.root || parsed.root.type !== "object") {
        throw new Error("the scene text is not a JSON object");
    }
    const node = parsed.byPointer.get(pointer);
    if (node) {
        if (value === undefined) return removeMember(text, node);
        const own = node.member && startsLine(text, node.member.keyStart);
        const multiline = own && text.slice(node.parent.start, node.parent.end).includes("\n");
        const insert = formatValue(value, multiline ? indentAt(text, node.member.keyStart) : null);
        if (insert === text.slice(node.start, node.end)) return null;
        return {from: node.start, to: node.end, insert};
    }
    if (value === undefined) return null;
    // Climb to the nearest object that is there, wrapping the value in the objects missing
    // on the way.
    const tokens = pointerTokens(pointer);
    let wrapped = value;
    for (let n = tokens.length - 1; n >= 0; n--) {
        const parentPointer = tokens.slice(0, n).map((t) => "/" + escapeToken(t)).join("");
        const parent = parsed.byPointer.get(parentPointer);
        if (parent) {
            if (parent.type !== "object") {
                throw new Error(`${parentPointer || "the scene"} is not an object`);
            }
            return insertMember(text, parent, tokens[n], wrapped);
        }
        wrapped = {[tokens[n]]: wrapped};
    }
    return null;  // not reached: the root is an object
}

function insertMember(text, object, key, value) {
    const multiline = text.slice(object.start, object.end).includes("\n") ||
                      (object.members.length === 0 && object.pointer === "" && text.includes("\n"));
    const order = kOrder[object.pointer] || [];
    const rank = order.indexOf(key);
    const before = rank === -1 ? undefined : object.members.find((m) => {
        const r = order.indexOf(m.key);
        return r === -1 || r > rank;
    });
    if (object.members.length === 0) {
        const base = object.member && startsLine(text, object.member.keyStart)
            ? indentAt(text, object.member.keyStart) : indentAt(text, object.start);
        const inner = base + "  ";
        const member = JSON.stringify(key) + ": " + formatValue(value, multiline ? inner : null);
        const insert = multiline ? `{\n${inner}${member}\n${base}}` : `{${member}}`;
        return {from: object.start, to: object.end, insert};
    }
    const sample = before || object.members[object.members.length - 1];
    const onOwnLine = multiline && startsLine(text, sample.keyStart);
    const indent = onOwnLine ? indentAt(text, sample.keyStart) : "";
    const member = JSON.stringify(key) + ": " + formatValue(value, onOwnLine ? indent : null);
    if (before) {
        const insert = onOwnLine ? `${member},\n${indent}` : `${member}, `;
        return {from: before.keyStart, to: before.keyStart, insert};
    }
    const last = object.members[object.members.length - 1].value;
    const insert = onOwnLine ? `,\n${indent}${member}` : `, ${member}`;
    return {from: last.end, to: last.end, insert};
}

function removeMember(text, node) {
    const member = node.member;
    if (!member) return null;
    const parent = node.parent;
    const index = parent.members.indexOf(member);
    if (parent.members.length === 1) {
        return {from: parent.start, to: parent.end, insert: "{}"};
    }
    if (index < parent.members.length - 1) {
        // Up to the next member's key: its comma and the line break go with it.
        return {from: member.keyStart, to: parent.members[index + 1].keyStart, insert: ""};
    }
    // The last member: from the end of the one before it (its comma goes).
    return {from: parent.members[index - 1].value.end, to: node.end, insert: ""};
}
