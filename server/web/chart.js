// The speed-against-accuracy tab: the bench's measurements (GET /v1/charts/speed-accuracy) as
// one log-log chart per scene, error against time, one curve per sampling method, POV-Ray's
// points beside them, and each curve's sentence on what it means. Drawn as SVG, by hand.

import {apiFetch} from "./api.js";

const SVG = "http://www.w3.org/2000/svg";
const kColors = ["#2f6fdf", "#d9480f", "#2b8a3e", "#ae3ec9", "#e8a400", "#0c8599", "#c2255c"];
const kMetrics = {
    rmse: {label: "RMSE", axis: "RMSE against the reference"},
    relmse: {label: "relative MSE", axis: "relative MSE against the reference"},
    p99: {label: "99th-percentile error", axis: "99th-percentile pixel error"},
};
const kPovraySentence =
    "POV-Ray 3.7 rendering the same scene with its own adaptive anti-aliasing at the settings " +
    "shown, timed on the same machine: a point below and left of a curve is better than Tessera there.";

function el(name, attrs = {}, text) {
    const node = document.createElementNS(SVG, name);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
    if (text !== undefined) node.textContent = text;
    return node;
}

function html(name, className, text) {
    const node = document.createElement(name);
    if (className) node.className = className;
    if (text !== undefined) node.textContent = text;
    return node;
}

// Log-scale axis over [lo, hi] (both > 0), padded a little; ticks at 1, 2, 5 per decade when
// the range is short, at every decade otherwise.
function logScale(lo, hi, from, to) {
    let a = Math.log10(lo);
    let b = Math.log10(hi);
    if (b - a < 0.3) {
        const mid = (a + b) / 2;
        a = mid - 0.3;
        b = mid + 0.3;
    }
    const pad = (b - a) * 0.08;
    a -= pad;
    b += pad;
    const map = (v) => from + ((Math.log10(v) - a) / (b - a)) * (to - from);
    const ticks = [];
    const steps = b - a < 2.5 ? [1, 2, 5] : [1];
    for (let d = Math.floor(a); d <= Math.ceil(b); d++) {
        for (const s of steps) {
            const v = s * 10 ** d;
            const l = Math.log10(v);
            if (l >= a && l <= b) ticks.push({v, major: s === 1});
        }
    }
    return {map, ticks};
}

function tickLabel(v) {
    if (v >= 1000 || v < 0.001) return v.toExponential(0).replace("e+", "e");
    return String(Number(v.toPrecision(2)));
}

function value(point, metric) {
    const v = point && point[metric];
    return typeof v === "number" && v > 0 && Number.isFinite(v) ? v : null;
}

function drawScene(scene, metric) {
    const W = 760;
    const H = 430;
    const m = {left: 70, right: 18, top: 14, bottom: 50};
    const curves = (scene.curves || []).map((c, i) => ({
        ...c,
        color: kColors[i % kColors.length],
        points: (c.points || []).filter((p) => value(p, metric) !== null && p.time_s > 0)
            .sort((p, q) => p.time_s - q.time_s),
    }));
    const povray = (scene.povray || []).filter((p) => value(p, metric) !== null && p.time_s > 0);
    const all = curves.flatMap((c) => c.points).concat(povray);

    const figure = html("figure", "chart");
    const title = `${scene.scene || "scene"}${scene.size ? ` at ${scene.size}` : ""}`;
    const caption = html("figcaption", "", title);
    const ref = scene.reference;
    if (ref) {
        caption.append(html("span", "muted",
            ` · reference: ${ref.samples ?? "?"} samples, ${ref.sampler ?? "?"} sampler` +
            (ref.seeds_rmse ? `, noise between reference seeds RMSE ${ref.seeds_rmse}` : "")));
    }
    figure.append(caption);
    if (all.length === 0) {
        figure.append(html("p", "muted", `No ${kMetrics[metric].label} values for this scene.`));
        return figure;
    }

    const times = all.map((p) => p.time_s);
    const errors = all.map((p) => value(p, metric));
    const floor = metric === "rmse" && ref && ref.seeds_rmse > 0 ? ref.seeds_rmse : null;
    if (floor) errors.push(floor);
    const x = logScale(Math.min(...times), Math.max(...times), m.left, W - m.right);
    const y = logScale(Math.min(...errors), Math.max(...errors), H - m.bottom, m.top);

    const svg = el("svg", {viewBox: `0 0 ${W} ${H}`, role: "img", class: "plot",
                           "aria-label": `${kMetrics[metric].label} against render time, ${title}`});
    const grid = el("g", {class: "grid"});
    for (const t of x.ticks) {
        const px = x.map(t.v);
        grid.append(el("line", {x1: px, x2: px, y1: m.top, y2: H - m.bottom, class: t.major ? "major" : "minor"}));
        grid.append(el("text", {x: px, y: H - m.bottom + 18, "text-anchor": "middle"}, tickLabel(t.v)));
    }
    for (const t of y.ticks) {
        const py = y.map(t.v);
        grid.append(el("line", {x1: m.left, x2: W - m.right, y1: py, y2: py, class: t.major ? "major" : "minor"}));
        grid.append(el("text", {x: m.left - 8, y: py + 4, "text-anchor": "end"}, tickLabel(t.v)));
    }
    svg.append(grid);
    svg.append(el("rect", {x: m.left, y: m.top, width: W - m.left - m.right, height: H - m.top - m.bottom, class: "frame"}));
    svg.append(el("text", {x: (m.left + W - m.right) / 2, y: H - 10, "text-anchor": "middle", class: "axis"},
                  "render time, seconds (log scale)"));
    svg.append(el("text", {x: 16, y: (m.top + H - m.bottom) / 2, "text-anchor": "middle", class: "axis",
                           transform: `rotate(-90 16 ${(m.top + H - m.bottom) / 2})`},
                  `${kMetrics[metric].axis} (log)`));

    if (floor) {
        const py = y.map(floor);
        svg.append(el("line", {x1: m.left, x2: W - m.right, y1: py, y2: py, class: "floor"}));
        svg.append(el("text", {x: W - m.right - 6, y: py - 6, "text-anchor": "end", class: "floor-label"},
                      "reference noise"));
    }

    for (const c of curves) {
        const g = el("g", {class: "curve"});
        const d = c.points.map((p, i) => `${i ? "L" : "M"}${x.map(p.time_s).toFixed(1)},${y.map(value(p, metric)).toFixed(1)}`).join("");
        g.append(el("path", {d, fill: "none", stroke: c.color, "stroke-width": 2.2}));
        for (const p of c.points) {
            const dot = el("circle", {cx: x.map(p.time_s), cy: y.map(value(p, metric)), r: 4.2, fill: c.color});
            dot.append(el("title", {}, `${c.label || c.method}, ${p.setting}: ${p.time_s} s, ${kMetrics[metric].label} ${value(p, metric)}`));
            g.append(dot);
        }
        svg.append(g);
    }
    if (povray.length) {
        const g = el("g", {class: "povray"});
        for (const p of povray) {
            const cx = x.map(p.time_s);
            const cy = y.map(value(p, metric));
            const mark = el("path", {d: `M${cx},${cy - 6}L${cx + 6},${cy}L${cx},${cy + 6}L${cx - 6},${cy}Z`});
            mark.append(el("title", {}, `POV-Ray ${p.setting}: ${p.time_s} s, ${kMetrics[metric].label} ${value(p, metric)}`));
            g.append(mark);
            g.append(el("text", {x: cx + 9, y: cy + 4}, p.setting));
        }
        svg.append(g);
    }
    figure.append(svg);

    // The legend is also the explanation: one sentence per curve.
    const legend = html("ul", "legend");
    for (const c of curves) {
        const li = html("li");
        const key = el("svg", {width: 26, height: 12, "aria-hidden": "true", class: "key"});
        key.append(el("line", {x1: 1, x2: 25, y1: 6, y2: 6, stroke: c.color, "stroke-width": 2.5}));
        key.append(el("circle", {cx: 13, cy: 6, r: 3.6, fill: c.color}));
        li.append(key, html("strong", "", c.label || c.method));
        if (c.description) li.append(document.createTextNode(": " + c.description));
        legend.append(li);
    }
    if (povray.length) {
        const li = html("li");
        const key = el("svg", {width: 26, height: 12, "aria-hidden": "true", class: "key povray"});
        key.append(el("path", {d: "M13,1L18,6L13,11L8,6Z"}));
        li.append(key, html("strong", "", "POV-Ray"), document.createTextNode(": " + kPovraySentence));
        legend.append(li);
    }
    if (floor) {
        const li = html("li");
        const key = el("svg", {width: 26, height: 12, "aria-hidden": "true", class: "key"});
        key.append(el("line", {x1: 1, x2: 25, y1: 6, y2: 6, class: "floor"}));
        li.append(key, html("strong", "", "Reference noise"), document.createTextNode(
            ": the difference between two reference renders with different seeds; errors near " +
            "this line are as small as this benchmark can measure."));
        legend.append(li);
    }
    figure.append(legend);
    return figure;
}

// Fetches the data and draws it into `host`; `meta` says when and where it was measured;
// `metricSelect` picks the error measure.
export async function showCharts(host, meta, metricSelect) {
    host.replaceChildren(html("p", "muted", "Loading the benchmark data…"));
    let data;
    try {
        const res = await apiFetch("/v1/charts/speed-accuracy");
        if (res.status === 404) {
            const body = await res.json().catch(() => null);
            const box = html("div", "empty-chart");
            box.append(html("p", "big", "No benchmark data yet."));
            box.append(html("p", "muted", (body && body.error && body.error.message) ||
                "The server has no speed-accuracy.json to show."));
            host.replaceChildren(box);
            metricSelect.disabled = true;
            return;
        }
        if (!res.ok) throw new Error(`status ${res.status}`);
        data = await res.json();
    } catch (e) {
        host.replaceChildren(html("p", "muted", `The benchmark data could not be loaded (${e.message}).`));
        return;
    }
    const scenes = Array.isArray(data.scenes) ? data.scenes : [];
    meta.textContent = [data.machine && `Measured on ${data.machine}`, data.generated && `on ${data.generated}`]
        .filter(Boolean).join(" ") + (data.machine || data.generated ? "." : "") +
        " Lower is more accurate, further left is faster: the best methods run along the bottom-left.";

    const present = Object.keys(kMetrics).filter((k) => scenes.some((s) =>
        (s.curves || []).some((c) => (c.points || []).some((p) => value(p, k) !== null))));
    metricSelect.replaceChildren(...(present.length ? present : ["rmse"]).map(
        (k) => new Option(kMetrics[k].label, k)));
    metricSelect.disabled = present.length < 2;
    const draw = () => {
        host.replaceChildren(...scenes.map((s) => drawScene(s, metricSelect.value)));
        if (scenes.length === 0) host.replaceChildren(html("p", "muted", "The data has no scenes."));
    };
    metricSelect.onchange = draw;
    draw();
}
