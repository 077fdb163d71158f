// The dashboard page: draws the feeder once from /layout.json, then redraws the step it
// shows from each state the server pushes on /events (the whole run so far each time, so
// a state skipped by a slow page loses nothing). No library, no network beyond this server.
"use strict";

// Okabe-Ito: colour-blind-safe. Islands take them in order; the grid-tied one is black.
const OKABE_ITO = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442"];
const TG_COLOUR = "#000000";
const DEAD = "#9a9a9a";
const PHASES = { 0: "run finished", 2: "phase 2: flexibility ranges", 3: "phase 3: plan", 4: "phase 4: operation" };
const SVG_NS = "http://www.w3.org/2000/svg";

let layout = null;
let state = null;
let shownStep = null;  // replay: the slider's step; live: null (the newest)

function el(name, attrs, parent, text) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}

function setText(id, text) {
  document.getElementById(id).textContent = text;
}

function fmt(v, digits) {
  return v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
}

// ---- the feeder map ----------------------------------------------------------------

let toScreen = null;

function drawFeeder() {
  const svg = document.getElementById("feeder");
  svg.innerHTML = "";
  const xs = layout.buses.map((b) => b.x), ys = layout.buses.map((b) => b.y);
  const minX = Math.min(...xs), maxX = Math.max(...xs), minY = Math.min(...ys), maxY = Math.max(...ys);
  const pad = 0.06 * Math.max(maxX - minX, maxY - minY, 1);
  // Bus coordinates grow upwards; the screen's y grows downwards.
  toScreen = (x, y) => [x - minX + pad, maxY - y + pad];
  svg.setAttribute("viewBox", `0 0 ${maxX - minX + 2 * pad} ${maxY - minY + 2 * pad}`);
  svg.setAttribute("preserveAspectRatio", "xMidYMid meet");
  const scale = (maxX - minX + 2 * pad) / 1000;  // symbol sizes relative to the drawing
  svg.dataset.scale = scale;
  svg.style.fontSize = `${18 * scale}px`;
  svg.style.strokeWidth = "0";
  const style = el("style", {}, svg);
  style.textContent = `#feeder text { stroke-width: ${5 * scale}px; } #feeder .block-label { font-size: ${26 * scale}px; }`;

  const byBlock = {};
  for (const l of layout.lines) {
    if (!l.block) continue;
    (byBlock[l.block] = byBlock[l.block] || []).push(l);
  }
  const blocksG = el("g", { id: "blocks" }, svg);
  for (const name of layout.blocks) {
    const g = el("g", { class: "block", "data-name": name, "data-energized": "0", "data-island": "-1" }, blocksG);
    for (const l of byBlock[name] || []) {
      const [x1, y1] = toScreen(l.x1, l.y1), [x2, y2] = toScreen(l.x2, l.y2);
      el("line", { class: "line dead", x1, y1, x2, y2, stroke: DEAD, "stroke-width": 3 * scale,
                   "stroke-dasharray": `${8 * scale} ${6 * scale}` }, g);
    }
    const buses = layout.buses.filter((b) => b.block === name);
    if (buses.length > 0 && (byBlock[name] || []).length > 0) {
      const cx = buses.reduce((a, b) => a + b.x, 0) / buses.length;
      const cy = buses.reduce((a, b) => a + b.y, 0) / buses.length;
      const [sx, sy] = toScreen(cx, cy);
      el("text", { class: "block-label", x: sx, y: sy - 10 * scale, "text-anchor": "middle" }, g, name);
    }
  }
  // Houses: a dot at their bus, filled when served.
  const housesG = el("g", { id: "houses" }, svg);
  for (const h of layout.houses) {
    const [x, y] = toScreen(h.x, h.y);
    const r = 7 * scale;
    const house = el("g", { class: "house", "data-id": h.id, "data-gei": h.gei ? "1" : "0", "data-served": "0" }, housesG);
    if (h.gei) el("circle", { cx: x + 12 * scale, cy: y - 12 * scale, r, stroke: "#000", "stroke-width": 2 * scale }, house);
    else el("rect", { x: x + 12 * scale - r, y: y - 12 * scale - r, width: 2 * r, height: 2 * r, stroke: "#000",
                     "stroke-width": 2 * scale }, house);
  }
  // Switches between blocks: a square (ESW) or a diamond marked SSW, filled when closed.
  const swG = el("g", { id: "switches" }, svg);
  for (const w of layout.switches) {
    const [x1, y1] = toScreen(w.x1, w.y1), [x2, y2] = toScreen(w.x2, w.y2);
    const g = el("g", { class: "switch", "data-name": w.name, "data-type": w.type, "data-closed": "0" }, swG);
    el("line", { class: "tie", x1, y1, x2, y2, stroke: "#000", "stroke-width": 3 * scale, "stroke-dasharray": `${4 * scale} ${4 * scale}` }, g);
    const mx = (x1 + x2) / 2, my = (y1 + y2) / 2, s = 13 * scale;
    if (w.type === "SSW")
      el("polygon", { class: "mark", points: `${mx},${my - s * 1.3} ${mx + s * 1.3},${my} ${mx},${my + s * 1.3} ${mx - s * 1.3},${my}`,
                      stroke: "#000", "stroke-width": 3 * scale, fill: "#fff" }, g);
    else el("rect", { class: "mark", x: mx - s, y: my - s, width: 2 * s, height: 2 * s, stroke: "#000", "stroke-width": 3 * scale, fill: "#fff" }, g);
    el("text", { class: "switch-label", x: mx + 1.6 * s, y: my - 1.2 * s }, g, w.type === "SSW" ? `${w.name} SSW` : w.name);
  }
  // Sources: the GFMs (triangles), the PVs (small suns) and the transmission grid.
  const srcG = el("g", { id: "sources" }, svg);
  for (const g of layout.gfms) {
    const [x, y] = toScreen(g.x, g.y), s = 22 * scale;
    const gg = el("g", { class: "gfm", "data-name": g.name, "data-tripped": "0" }, srcG);
    el("polygon", { points: `${x},${y - s} ${x + s},${y + s * 0.8} ${x - s},${y + s * 0.8}`, fill: "#009E73", stroke: "#000", "stroke-width": 3 * scale }, gg);
    el("text", { x: x + s * 1.2, y: y + s * 0.5, "font-weight": "bold" }, gg, `${g.name} (GFM)`);
  }
  for (const p of layout.pvs) {
    const [x, y] = toScreen(p.x, p.y), r = 8 * scale;
    const pg = el("g", { class: "pv", "data-name": p.name }, srcG);
    el("circle", { cx: x - 14 * scale, cy: y + 14 * scale, r, fill: "#F0E442", stroke: "#000", "stroke-width": 2 * scale }, pg);
    el("title", {}, pg, `${p.name}: PV ${p.p_rated_kw} kW`);
  }
  {
    const t = layout.tg, [x, y] = toScreen(t.x, t.y), s = 24 * scale;
    const tg = el("g", { id: "tg", "data-connected": "0", "data-available": "0" }, srcG);
    el("rect", { x: x - s, y: y - s, width: 2 * s, height: 2 * s, fill: "#fff", stroke: "#000", "stroke-width": 4 * scale }, tg);
    el("text", { x, y: y + 6 * scale, "text-anchor": "middle", "font-weight": "bold" }, tg, "TG");
    el("text", { class: "tg-note", x, y: y + s + 22 * scale, "text-anchor": "middle" }, tg, "");
  }
  drawLegend();
}

function legendItem(parent, draw, label) {
  const item = document.createElement("span");
  item.className = "item";
  const svg = el("svg", { viewBox: "0 0 34 20" }, item);
  draw(svg);
  item.appendChild(document.createTextNode(label));
  parent.appendChild(item);
}

function drawLegend() {
  const lg = document.getElementById("legend");
  lg.innerHTML = "";
  legendItem(lg, (s) => el("line", { x1: 2, y1: 10, x2: 32, y2: 10, stroke: DEAD, "stroke-width": 3, "stroke-dasharray": "5 4" }, s), "de-energized");
  legendItem(lg, (s) => el("line", { x1: 2, y1: 10, x2: 32, y2: 10, stroke: OKABE_ITO[0], "stroke-width": 6 }, s), "island 1");
  legendItem(lg, (s) => el("line", { x1: 2, y1: 10, x2: 32, y2: 10, stroke: OKABE_ITO[1], "stroke-width": 6 }, s), "island 2");
  legendItem(lg, (s) => el("line", { x1: 2, y1: 10, x2: 32, y2: 10, stroke: TG_COLOUR, "stroke-width": 6 }, s), "tied to the grid");
  legendItem(lg, (s) => el("rect", { x: 10, y: 3, width: 14, height: 14, fill: "#000", stroke: "#000", "stroke-width": 2 }, s), "ESW closed");
  legendItem(lg, (s) => el("rect", { x: 10, y: 3, width: 14, height: 14, fill: "#fff", stroke: "#000", "stroke-width": 2 }, s), "ESW open");
  legendItem(lg, (s) => el("polygon", { points: "17,1 26,10 17,19 8,10", fill: "#fff", stroke: "#000", "stroke-width": 2 }, s), "SSW (synchronizing), open");
  legendItem(lg, (s) => el("polygon", { points: "17,2 27,18 7,18", fill: "#009E73", stroke: "#000", "stroke-width": 2 }, s), "GFM battery");
  legendItem(lg, (s) => el("circle", { cx: 17, cy: 10, r: 6, fill: "#F0E442", stroke: "#000", "stroke-width": 2 }, s), "PV");
  legendItem(lg, (s) => el("rect", { x: 7, y: 1, width: 20, height: 18, fill: "#fff", stroke: "#000", "stroke-width": 3 }, s), "transmission grid");
  legendItem(lg, (s) => el("circle", { cx: 17, cy: 10, r: 6, fill: "#000", stroke: "#000", "stroke-width": 2 }, s), "GEI house served (ring: not)");
  legendItem(lg, (s) => el("rect", { x: 11, y: 4, width: 12, height: 12, fill: "#000", stroke: "#000", "stroke-width": 2 }, s), "passive house served");
}

// Island colours: by island number in order of appearance, the grid-tied island black.
function islandColours(grid) {
  const colours = {};
  let next = 0;
  const tgBlock = grid.blocks.find((b) => b.name === layout.tg.block);
  const tgIsland = grid.tg_connected && tgBlock && tgBlock.energized ? tgBlock.island : null;
  for (const b of grid.blocks) {
    if (!b.energized || b.island in colours) continue;
    colours[b.island] = b.island === tgIsland ? TG_COLOUR : OKABE_ITO[next++ % OKABE_ITO.length];
  }
  return colours;
}

function updateFeeder(step) {
  const svg = document.getElementById("feeder");
  const grid = step && step.grid;
  if (!grid) return;
  const colours = islandColours(grid);
  const islands = Object.keys(colours).length;
  const islandsEl = document.getElementById("islands");
  islandsEl.dataset.islands = String(islands);
  islandsEl.textContent = islands === 1 ? "1 island" : `${islands} islands`;
  const energized = {};
  for (const b of grid.blocks) {
    energized[b.name] = b;
    const g = svg.querySelector(`.block[data-name="${b.name}"]`);
    if (!g) continue;
    g.dataset.energized = b.energized ? "1" : "0";
    g.dataset.island = String(b.island);
    const sc = Number(svg.dataset.scale);
    for (const line of g.querySelectorAll("line")) {
      line.setAttribute("class", b.energized ? "line live" : "line dead");
      line.setAttribute("stroke", b.energized ? colours[b.island] : DEAD);
      line.setAttribute("stroke-width", (b.energized ? 8 : 3) * sc);
      line.setAttribute("stroke-dasharray", b.energized ? "none" : `${8 * sc} ${6 * sc}`);
    }
  }
  for (const w of grid.switches) {
    const g = svg.querySelector(`.switch[data-name="${w.name}"]`);
    if (!g) continue;
    g.dataset.closed = w.closed ? "1" : "0";
    g.querySelector(".mark").setAttribute("fill", w.closed ? "#000" : "#fff");
    const tie = g.querySelector(".tie");
    const a = energized[layout.switches.find((s) => s.name === w.name).block_a];
    tie.setAttribute("stroke", w.closed && a && a.energized ? colours[a.island] : "#000");
    tie.setAttribute("stroke-dasharray", w.closed ? "none" : `${4 * svg.dataset.scale} ${4 * svg.dataset.scale}`);
  }
  const served = new Set(grid.served_houses);
  for (const h of svg.querySelectorAll(".house")) {
    const on = served.has(Number(h.dataset.id));
    h.dataset.served = on ? "1" : "0";
    h.firstChild.setAttribute("fill", on ? "#000" : "#fff");
  }
  for (const m of grid.gfms) {
    const g = svg.querySelector(`.gfm[data-name="${m.name}"]`);
    if (!g) continue;
    g.dataset.tripped = m.tripped ? "1" : "0";
    g.firstChild.setAttribute("fill", m.tripped ? "#D55E00" : "#009E73");
  }
  const tg = svg.querySelector("#tg");
  tg.dataset.connected = grid.tg_connected ? "1" : "0";
  tg.dataset.available = grid.tg_available ? "1" : "0";
  tg.firstChild.setAttribute("fill", grid.tg_connected ? "#000" : "#fff");
  tg.querySelector("text").setAttribute("fill", grid.tg_connected ? "#fff" : "#000");
  tg.querySelector(".tg-note").textContent = grid.tg_connected ? "connected" : grid.tg_available ? "available" : `out until ${layout.tg.returns_at}`;
}

// ---- strip charts --------------------------------------------------------------------

// series: [{name, colour, points: [[step, value]], dash}], limits: [{value, label}]
function lineChart(id, series, limits, opts) {
  const svg = document.getElementById(id);
  svg.innerHTML = "";
  const W = 480, H = 150, L = 58, R = 24, T = 8, B = 26;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const n = Math.max(layout.total_steps, 1);
  let vals = [];
  for (const s of series) for (const p of s.points) if (Number.isFinite(p[1])) vals.push(p[1]);
  for (const l of limits) vals.push(l.value);
  if (opts && opts.bars) for (const b of opts.bars) vals.push(b.parts.reduce((a, p) => a + p.value, 0));
  if (opts && opts.floor !== undefined) vals.push(opts.floor);
  if (vals.length === 0) vals = [0, 1];
  let lo = Math.min(...vals), hi = Math.max(...vals);
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  const padv = 0.08 * (hi - lo);
  // A chart with a floor (counts, energy) starts at it; the others get a margin.
  lo = opts && opts.floor !== undefined && lo >= opts.floor ? lo : lo - padv;
  hi += padv + (opts && (opts.bars || opts.legend) ? 0.15 * (hi - lo) : 0);
  const X = (k) => L + (n <= 1 ? 0 : (k / (n - 1)) * (W - L - R));
  const Y = (v) => T + (1 - (v - lo) / (hi - lo)) * (H - T - B);
  for (let i = 0; i <= 3; i++) {
    const v = lo + (i / 3) * (hi - lo);
    el("line", { class: "grid", x1: L, x2: W - R, y1: Y(v), y2: Y(v) }, svg);
    el("text", { x: L - 4, y: Y(v) + 4, "text-anchor": "end" }, svg, Math.abs(hi - lo) < 0.5 ? v.toFixed(3) : Math.abs(hi - lo) < 5 ? v.toFixed(2) : v.toFixed(0));
  }
  el("line", { class: "axis", x1: L, x2: L, y1: T, y2: H - B }, svg);
  el("line", { class: "axis", x1: L, x2: W - R, y1: H - B, y2: H - B }, svg);
  const every = Math.max(1, Math.ceil(n / 6));
  for (let k = 0; k < n; k += every) {
    el("text", { x: X(k), y: H - 8, "text-anchor": "middle" }, svg, stepTime(k));
  }
  // Limits at the same value (the band's edge and the nadir limit, often) share one line.
  const merged = [];
  for (const l of limits) {
    const same = merged.find((m) => Math.abs(m.value - l.value) < 1e-9);
    if (same) same.label += ` · ${l.label}`;
    else merged.push({ ...l });
  }
  for (const l of merged) {
    el("line", { class: "limit", x1: L, x2: W - R, y1: Y(l.value), y2: Y(l.value) }, svg);
    el("text", { x: W - R - 2, y: Y(l.value) - 3, "text-anchor": "end", fill: "#a04400" }, svg, l.label);
  }
  if (opts && opts.bars) {
    const bw = Math.max(3, ((W - L - R) / n) * 0.6);
    for (const p of opts.bars) {
      let base = 0;
      for (const part of p.parts) {
        if (part.value > 0)
          el("rect", { x: X(p.step) - bw / 2, y: Y(base + part.value), width: bw, height: Y(base) - Y(base + part.value), fill: part.colour }, svg);
        base += part.value;
      }
    }
  }
  for (const s of series) {
    const pts = s.points.filter((p) => Number.isFinite(p[1]));
    if (pts.length === 0) continue;
    el("polyline", { points: pts.map((p) => `${X(p[0])},${Y(p[1])}`).join(" "), fill: "none", stroke: s.colour,
                     "stroke-width": 3, "stroke-dasharray": s.dash || "none" }, svg);
    for (const p of pts) el("circle", { cx: X(p[0]), cy: Y(p[1]), r: 3.5, fill: s.colour }, svg);
  }
  if (opts && opts.cursor !== undefined && opts.cursor !== null) {
    el("line", { class: "cursor", x1: X(opts.cursor), x2: X(opts.cursor), y1: T, y2: H - B }, svg);
  }
  // A legend inside the chart, one entry per series.
  let lx = L + 6;
  for (const s of series.concat(opts && opts.legend ? opts.legend : [])) {
    el("rect", { x: lx, y: T + 2, width: 14, height: 6, fill: s.colour }, svg);
    el("text", { x: lx + 18, y: T + 9 }, svg, s.name);
    lx += 24 + 7.2 * s.name.length;
  }
}

function stepTime(k) {
  const [h, m] = layout.start.split(":").map(Number);
  const t = h * 3600 + m * 60 + k * layout.dt_s;
  return `${String(Math.floor(t / 3600) % 24).padStart(2, "0")}:${String(Math.floor((t % 3600) / 60)).padStart(2, "0")}`;
}

function updateCharts(steps, upto) {
  const shown = steps.filter((s) => s.step <= upto);
  const withGrid = shown.filter((s) => s.grid);
  const lim = layout.limits;
  const gfmNames = layout.gfms.map((g) => g.name);
  const colour = (i) => OKABE_ITO[i % OKABE_ITO.length];
  const seriesOf = (field, dash, suffix) => gfmNames.map((name, i) => ({
    name: name + (suffix || ""), colour: colour(i), dash,
    points: withGrid.map((s) => { const m = s.grid.gfms.find((g) => g.name === name); return [s.step, m ? m[field] : NaN]; }),
  }));
  const cursor = state.mode === "replay" ? upto : null;
  lineChart("chart-freq", seriesOf("f_hz").concat(seriesOf("nadir_hz", "4 3", " nadir")),
            [{ value: lim.frequency_min_hz, label: `${lim.frequency_min_hz} Hz` },
             { value: lim.frequency_max_hz, label: `${lim.frequency_max_hz} Hz` },
             { value: 60 - lim.nadir_max_deviation_hz, label: "nadir limit" }], { cursor });
  lineChart("chart-rocof", seriesOf("rocof_hz_s"),
            [{ value: lim.rocof_hz_per_s, label: `+${lim.rocof_hz_per_s}` }, { value: -lim.rocof_hz_per_s, label: `−${lim.rocof_hz_per_s}` }], { cursor });
  lineChart("chart-power", seriesOf("p_kw"), layout.gfms.slice(0, 1).map((g) => ({ value: g.s_rated_kva, label: `rating ${g.s_rated_kva} kVA` })), { cursor });
  lineChart("chart-energy", seriesOf("energy_kwh"),
            layout.gfms.length ? [{ value: layout.gfms[0].soc_min * layout.gfms[0].e_max_kwh, label: "floor" }] : [], { cursor, floor: 0 });
  const withEvents = shown.filter((s) => s.events);
  lineChart("chart-houses", [], [], {
    cursor, floor: 0,
    bars: withEvents.map((s) => ({ step: s.step, parts: [
      { value: s.events.gei_houses_served, colour: "#0072B2" },
      { value: s.events.houses_served - s.events.gei_houses_served, colour: "#E69F00" }] })),
    legend: [{ name: "GEI", colour: "#0072B2" }, { name: "passive", colour: "#E69F00" }],
  });
  lineChart("chart-restored", [{ name: "restored", colour: "#009E73", points: withEvents.map((s) => [s.step, s.events.restored_kwh]) }], [], { cursor, floor: 0 });
}

// ---- status, events ----------------------------------------------------------------

function eventKind(text) {
  if (text.startsWith("refused")) return "refused";
  if (text.includes("absent")) return "absent";
  if (text.includes("tripped")) return "trip";
  if (text.includes("transmission grid")) return "tg";
  if (text.includes("merged")) return "merged";
  return "closed";
}

function updateEvents(steps, upto) {
  const list = document.getElementById("events");
  list.innerHTML = "";
  const shown = steps.filter((s) => s.step <= upto && s.events).reverse();
  for (const s of shown) {
    for (const text of s.events.list) {
      const li = document.createElement("li");
      li.dataset.kind = eventKind(text);
      li.dataset.step = s.step;
      const when = document.createElement("span");
      when.className = "when";
      when.textContent = `${s.time} (step ${s.step})`;
      li.appendChild(when);
      li.appendChild(document.createTextNode(text));
      list.appendChild(li);
    }
  }
  if (list.children.length === 0) {
    const li = document.createElement("li");
    li.textContent = "no event yet";
    list.appendChild(li);
  }
}

function updateStatus(step, steps) {
  const stepEl = document.getElementById("step");
  stepEl.dataset.step = step ? String(step.step) : "-1";
  stepEl.textContent = step ? `Step ${step.step} / ${layout.total_steps - 1}` : "Step –";
  setText("time", step ? step.time : "--:--");
  const phaseEl = document.getElementById("phase");
  let phase = state.phase;
  if (state.mode === "replay") phase = state.finished ? 0 : -1;
  phaseEl.dataset.phase = String(phase);
  phaseEl.textContent = state.mode === "live" && state.clock_step !== step?.step && phase > 0
    ? `step ${state.clock_step} ${PHASES[phase] || ""}` : PHASES[phase] || (state.mode === "replay" ? "run cut short" : "waiting for the run");
  setText("mode", state.mode === "replay" ? "REPLAY" : state.finished ? "LIVE · finished" : "LIVE");
  // Houses and energy: the latest GridEvents at or before the step shown.
  const ev = [...steps].reverse().find((s) => s.events && step && s.step <= step.step);
  const e = ev ? ev.events : null;
  setText("houses-step", ev ? `(during step ${ev.step})` : "");
  setText("houses-served", e ? String(e.houses_served) : "–");
  setText("houses-gei", e ? String(e.gei_houses_served) : "–");
  setText("houses-passive", e ? String(e.houses_served - e.gei_houses_served) : "–");
  setText("restored-kwh", e ? fmt(e.restored_kwh, e.restored_kwh >= 100 ? 0 : 1) : "–");
  setText("refused", e ? String(e.refused_commands) : "–");
  setText("absent", e ? String(e.absent_houses.length) : "–");
  // The plan: this step's once it has come, else the last one applied.
  const withPlan = [...steps].reverse().find((s) => s.plan && step && s.step <= step.step);
  const p = withPlan ? withPlan.plan : null;
  setText("plan-step", withPlan ? `(plan of step ${withPlan.step})` : "");
  setText("policy", p ? p.policy + (p.fallback ? " (fallback)" : "") : "–");
  setText("solve-s", p ? (p.solve_s === null ? "not recorded" : `${fmt(p.solve_s, 2)} s`) : "–");
  setText("gap", p ? `${fmt(100 * p.gap, 2)} %` : "–");
}

function render() {
  if (!layout || !state) return;
  const steps = state.steps;
  let k = state.current_step;
  if (state.mode === "replay") {
    const slider = document.getElementById("slider");
    document.getElementById("replay-bar").hidden = false;
    const withGrid = steps.filter((s) => s.grid).map((s) => s.step);
    slider.min = withGrid.length ? String(withGrid[0]) : "0";
    slider.max = String(state.current_step < 0 ? 0 : state.current_step);
    if (shownStep === null) shownStep = state.current_step;  // opens at the last step
    slider.value = String(shownStep);
    k = shownStep;
  }
  const step = steps.find((s) => s.step === k && s.grid) || null;
  document.getElementById("slider-label").textContent = step ? `${step.time} (step ${step.step})` : "";
  updateStatus(step, steps);
  updateFeeder(step);
  updateCharts(steps, k);
  updateEvents(steps, k);
  document.body.dataset.version = String(state.version);
}

function connect() {
  const link = document.getElementById("link");
  const source = new EventSource("events");
  source.addEventListener("state", (e) => {
    state = JSON.parse(e.data);
    link.dataset.state = "open";
    link.textContent = "connected";
    render();
  });
  source.onerror = () => {
    link.dataset.state = "closed";
    link.textContent = "reconnecting";
  };
}

async function main() {
  const res = await fetch("layout.json");
  layout = await res.json();
  setText("scenario", `${layout.scenario} · ${layout.start}–${layout.end}`);
  drawFeeder();
  document.getElementById("slider").addEventListener("input", (e) => {
    shownStep = Number(e.target.value);
    render();
  });
  connect();
}

main();
