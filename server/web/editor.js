// A plain code editor for the scene: a <textarea> (so typing, selection, undo, copy and the
// browser's own find all work as everywhere) over a <pre> that shows the same text with JSON
// highlighting, beside a gutter of line numbers that can mark a line (an error). Nothing is
// inserted as inline style or script, so it runs under the page's strict policy.

const kPlainAbove = 400_000;  // characters beyond which the text is shown unhighlighted

function escapeHtml(s) {
    return s.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

// JSON highlighting by a tokenizer that never fails: strings (keys apart), numbers, literals,
// punctuation; anything else is shown as it is.
function highlight(text) {
    const re = /("(?:[^"\\\n]|\\.)*"?)(\s*:)?|(-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)|\b(true|false|null)\b|([{}[\],:])/g;
    let out = "";
    let last = 0;
    for (let m = re.exec(text); m; m = re.exec(text)) {
        out += escapeHtml(text.slice(last, m.index));
        if (m[1] !== undefined) {
            const cls = m[2] !== undefined ? "t-key" : "t-str";
            out += `<span class="${cls}">${escapeHtml(m[1])}</span>`;
            if (m[2] !== undefined) out += `<span class="t-punct">${escapeHtml(m[2])}</span>`;
        } else if (m[3] !== undefined) {
            out += `<span class="t-num">${m[3]}</span>`;
        } else if (m[4] !== undefined) {
            out += `<span class="t-lit">${m[4]}</span>`;
        } else {
            out += `<span class="t-punct">${escapeHtml(m[5])}</span>`;
        }
        last = re.lastIndex;
    }
    return out + escapeHtml(text.slice(last));
}

export class Editor {
    constructor(host, {label = "Scene", describedBy} = {}) {
        this.host = host;
        host.classList.add("editor");
        host.innerHTML = `
            <div class="gutter" aria-hidden="true"><div class="gutter-lines"></div></div>
            <div class="code">
              <div class="layer">
                <div class="line-mark" hidden></div>
                <div class="line-current"></div>
                <pre class="highlight" aria-hidden="true"><code></code></pre>
              </div>
              <textarea spellcheck="false" autocapitalize="off" autocomplete="off"
                        autocorrect="off" wrap="off"></textarea>
            </div>`;
        this.gutter = host.querySelector(".gutter-lines");
        this.layer = host.querySelector(".layer");
        this.code = host.querySelector("code");
        this.mark = host.querySelector(".line-mark");
        this.current = host.querySelector(".line-current");
        this.area = host.querySelector("textarea");
        this.area.setAttribute("aria-label", label);
        if (describedBy) this.area.setAttribute("aria-describedby", describedBy);
        this.lineCount = 0;
        this.markedLine = 0;
        this.listeners = {change: [], cursor: []};
        this.tabEscapes = false;  // after Esc, Tab moves the focus instead of indenting

        this.area.addEventListener("input", () => this.changed());
        this.area.addEventListener("scroll", () => this.syncScroll());
        for (const event of ["keyup", "click", "select", "focus"]) {
            this.area.addEventListener(event, () => this.cursorMoved());
        }
        // Chromium sends many of these while it inserts a long text: reading the selection in
        // each would lay the page out every time, so they are taken once a frame.
        document.addEventListener("selectionchange", () => {
            if (document.activeElement === this.area) this.cursorMoved();
        });
        this.area.addEventListener("keydown", (e) => this.keydown(e));
        this.refresh();
    }

    on(event, fn) {
        this.listeners[event].push(fn);
    }

    get text() {
        return this.area.value;
    }

    // Replaces the whole text as one step of the undo history (Ctrl+Z brings the old back).
    setText(text) {
        this.replaceRange(0, this.area.value.length, text);
        this.setCursor(0, {focus: false});
    }

    // Replaces [from, to) with `insert` through the browser's editing, so that undo works.
    replaceRange(from, to, insert) {
        const area = this.area;
        const before = document.activeElement;
        const hadFocus = before === area;
        const scroll = [area.scrollTop, area.scrollLeft];
        area.focus({preventScroll: true});
        area.setSelectionRange(from, to);
        let done = false;
        try {
            done = document.execCommand && document.execCommand("insertText", false, insert);
        } catch {
            done = false;
        }
        if (!done || area.value.slice(from, from + insert.length) !== insert) {
            area.setRangeText(insert, from, to, "end");
            this.changed();
        }
        [area.scrollTop, area.scrollLeft] = scroll;
        // A control that changed the text keeps the focus.
        if (!hadFocus) {
            if (before && before !== document.body && before.focus) before.focus({preventScroll: true});
            else area.blur();
        }
    }

    // Puts the cursor at an offset, scrolls it into the middle of the view, and focuses.
    setCursor(offset, {focus = true} = {}) {
        const area = this.area;
        if (focus) area.focus({preventScroll: true});
        area.setSelectionRange(offset, offset);
        const line = area.value.slice(0, offset).split("\n").length;
        const lh = this.lineHeight();
        const top = (line - 1) * lh;
        if (top < area.scrollTop || top + lh > area.scrollTop + area.clientHeight) {
            area.scrollTop = Math.max(0, top - area.clientHeight / 3);
        }
        const column = offset - area.value.lastIndexOf("\n", offset - 1) - 1;
        const x = column * this.charWidth();
        if (x < area.scrollLeft || x > area.scrollLeft + area.clientWidth - 40) {
            area.scrollLeft = Math.max(0, x - area.clientWidth / 2);
        }
        this.syncScroll();
        this.showCursor();
    }

    // Marks one line (1-based) in the gutter and the text; 0 clears the mark.
    markLine(line, title = "") {
        if (line > 0) this.flush();
        const old = this.gutter.children[this.markedLine - 1];
        if (old) {
            old.classList.remove("marked");
            old.removeAttribute("title");
        }
        this.markedLine = line;
        const el = this.gutter.children[line - 1];
        if (el) {
            el.classList.add("marked");
            if (title) el.title = title;
        }
        this.mark.hidden = line <= 0;
        if (line > 0) this.mark.style.transform = `translateY(${(line - 1) * this.lineHeight()}px)`;
        this.host.classList.toggle("has-mark", line > 0);
    }

    cursor() {
        const offset = this.area.selectionStart;
        const before = this.area.value.slice(0, offset);
        const line = before.split("\n").length;
        return {offset, line, column: offset - before.lastIndexOf("\n")};
    }

    // ---- Inside ----

    lineHeight() {
        if (!this._lh) this._lh = parseFloat(getComputedStyle(this.area).lineHeight) || 20;
        return this._lh;
    }

    charWidth() {
        if (!this._cw) {
            const probe = document.createElement("span");
            probe.textContent = "0".repeat(100);
            this.code.appendChild(probe);
            this._cw = probe.getBoundingClientRect().width / 100 || 8;
            probe.remove();
        }
        return this._cw;
    }

    // Chromium inserts a pasted (or filled) text line by line, with an input event for each:
    // the highlighting is redone once a frame, not once a line.
    changed() {
        if (this.markedLine) this.markLine(0);
        this.dirty = true;
        if (!this.refreshFrame) {
            this.refreshFrame = requestAnimationFrame(() => {
                this.refreshFrame = 0;
                this.flush();
            });
        }
        for (const fn of this.listeners.change) fn(this.area.value);
        this.cursorMoved();
    }

    flush() {
        if (this.dirty) this.refresh();
    }

    refresh() {
        this.dirty = false;
        const text = this.area.value;
        const plain = text.length > kPlainAbove;
        this.host.classList.toggle("plain", plain);
        // A last empty line needs a character to have a height.
        this.code.innerHTML = plain ? "" : highlight(text) + "\n ";
        const lines = text.split("\n").length;
        if (lines !== this.lineCount) {
            const have = this.gutter.children.length;
            if (lines > have) {
                const frag = document.createDocumentFragment();
                for (let n = have + 1; n <= lines; n++) {
                    const div = document.createElement("div");
                    div.textContent = String(n);
                    frag.appendChild(div);
                }
                this.gutter.appendChild(frag);
            } else {
                while (this.gutter.children.length > lines) this.gutter.lastChild.remove();
            }
            this.lineCount = lines;
            this.host.style.setProperty("--gutter-digits", String(String(lines).length));
        }
        this.syncScroll();
    }

    syncScroll() {
        const {scrollTop, scrollLeft} = this.area;
        this.layer.style.transform = `translate(${-scrollLeft}px, ${-scrollTop}px)`;
        this.gutter.style.transform = `translateY(${-scrollTop}px)`;
    }

    cursorMoved() {
        if (this.cursorFrame) return;
        this.cursorFrame = requestAnimationFrame(() => {
            this.cursorFrame = 0;
            this.showCursor();
        });
    }

    showCursor() {
        const c = this.cursor();
        this.current.style.transform = `translateY(${(c.line - 1) * this.lineHeight()}px)`;
        for (const fn of this.listeners.cursor) fn(c);
    }

    keydown(e) {
        const area = this.area;
        if (e.key === "Escape") {
            this.tabEscapes = true;
            return;
        }
        if (e.key === "Tab" && !e.ctrlKey && !e.metaKey && !e.altKey) {
            if (this.tabEscapes) {
                this.tabEscapes = false;
                return;  // the browser moves the focus
            }
            e.preventDefault();
            this.indent(e.shiftKey);
            return;
        }
        this.tabEscapes = false;
        if (e.key === "Enter" && !e.ctrlKey && !e.metaKey && !e.altKey && !e.shiftKey) {
            // Keep the indentation; one more after an opening bracket; a closing bracket right
            // after the cursor goes to a line of its own.
            const v = area.value;
            const at = area.selectionStart;
            const lineStart = v.lastIndexOf("\n", at - 1) + 1;
            const indent = /^[ \t]*/.exec(v.slice(lineStart, at))[0];
            const before = v.slice(lineStart, at).trimEnd().slice(-1);
            const after = v.slice(area.selectionEnd).match(/^[ \t]*(.)?/)[1];
            const opens = before === "{" || before === "[";
            let insert = "\n" + indent + (opens ? "  " : "");
            let back = 0;
            if (opens && (after === "}" || after === "]")) {
                const tail = "\n" + indent;
                insert += tail;
                back = tail.length;
            }
            e.preventDefault();
            this.replaceRange(area.selectionStart, area.selectionEnd, insert);
            const pos = area.selectionEnd - back;
            area.setSelectionRange(pos, pos);
        }
    }

    // Tab: two spaces at the cursor, or before every selected line; Shift+Tab takes two away.
    indent(outdent) {
        const area = this.area;
        const v = area.value;
        const {selectionStart: s, selectionEnd: t} = area;
        if (!outdent && !v.slice(s, t).includes("\n")) {
            this.replaceRange(s, t, "  ");
            return;
        }
        const from = v.lastIndexOf("\n", s - 1) + 1;
        const lines = v.slice(from, t).split("\n");
        const changed = lines.map((l) => (outdent ? l.replace(/^ {1,2}/, "") : "  " + l)).join("\n");
        this.replaceRange(from, t, changed);
        area.setSelectionRange(from, from + changed.length);
    }
}
