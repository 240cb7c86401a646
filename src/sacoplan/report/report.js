// Draws the sacoplan report: the figures from the JSON block, linked time axes, the
// findings' zoom links, and the constraint tables of the chosen configuration on demand.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("sacoplan-report-data").textContent);
  const plotConfig = { responsive: true, displaylogo: false };
  const gantt = document.getElementById("gantt");
  const anglePlot = document.getElementById("angle-plot");
  const HOUR_MS = 3600 * 1000;

  function xAxes(gd) {
    return Object.keys(gd.layout).filter((k) => /^xaxis\d*$/.test(k));
  }

  // Keep the time axes of the timeline and the angle panels on the same range.
  let syncing = false;
  function follow(src, dst) {
    src.on("plotly_relayout", (ev) => {
      if (syncing) return;
      const update = {};
      const r0 = ev["xaxis.range[0]"], r1 = ev["xaxis.range[1]"];
      const range = ev["xaxis.range"] || (r0 !== undefined ? [r0, r1] : null);
      xAxes(dst).forEach((ax) => {
        if (range) update[ax + ".range"] = range;
        else if (ev["xaxis.autorange"]) update[ax + ".autorange"] = true;
      });
      if (!Object.keys(update).length) return;
      syncing = true;
      Plotly.relayout(dst, update).finally(() => { syncing = false; });
    });
  }

  const drawn = [
    Plotly.newPlot(gantt, data.figures.gantt.data, data.figures.gantt.layout, plotConfig),
    Plotly.newPlot(anglePlot, data.figures.angles.data, data.figures.angles.layout, plotConfig),
  ];
  // Event names where they fit, the id where only that fits, nothing in a sliver; drawn as
  // annotations, which the range slider does not copy.
  const eventTrace = data.figures.gantt.data.findIndex((t) => t.meta === "events");
  const events = data.figures.gantt.data[eventTrace];
  const fixedNotes = (data.figures.gantt.layout.annotations || []).slice();
  function labelEvents() {
    const ax = gantt._fullLayout.xaxis;
    const lo = ax.r2l(ax.range[0]), hi = ax.r2l(ax.range[1]);
    const msPerPx = (hi - lo) / ax._length;
    const notes = fixedNotes.slice();
    events.text.forEach((label, i) => {
      const start = ax.d2l(events.base[i]), end = start + events.x[i];
      if (end <= lo || start >= hi) return;
      const from = Math.max(start, lo);
      const px = (Math.min(end, hi) - from) / msPerPx;
      const id = label.split(" ")[0];
      const text = px > 6.2 * label.length + 10 ? label : (px > 6.2 * id.length + 10 ? id : "");
      if (!text) return;
      notes.push({ x: ax.l2d(from), y: events.y[i], xref: "x", yref: "y", text, showarrow: false,
        xanchor: "left", xshift: 3, font: { size: 11, color: events.textfont.color[i] } });
    });
    return Plotly.relayout(gantt, { annotations: notes });
  }
  Promise.all(drawn).then(labelEvents).then(() => {
    gantt.on("plotly_relayout", (ev) => {
      if (Object.keys(ev).some((k) => k.startsWith("xaxis"))) labelEvents();
    });
    window.addEventListener("resize", () => labelEvents());
    follow(gantt, anglePlot);
    document.body.dataset.figures = "drawn";
  });

  // Findings: a click on a time zooms the timeline to two hours around it.
  document.querySelectorAll("table.findings tbody tr").forEach((tr) => {
    tr.querySelector("a.goto").addEventListener("click", () => {
      const t = Number(tr.dataset.timeS);
      const t0 = data.axis.start_ms + (t * 1000) - HOUR_MS;
      const range = [t0, t0 + 2 * HOUR_MS].map((ms) => new Date(ms).toISOString()
        .replace("T", " ").replace("Z", ""));
      Plotly.relayout(gantt, { "xaxis.range": range });
    });
  });

  // Tables: inflate the packed cells of a configuration's tables and draw them.
  const tables = data.tables;
  const select = document.getElementById("config-select");
  const sideSelect = document.getElementById("side-select");
  const status = document.getElementById("tables-status");
  const holder = document.getElementById("tables-plots");
  const cache = new Map();
  const CACHE_MAX = 96;
  const COLOURSCALE = [[0, "#2e9e44"], [0.3333, "#2e9e44"], [0.3333, "#f4c20d"],
    [0.6667, "#f4c20d"], [0.6667, "#d93025"], [1, "#d93025"]];
  const TYPE_NAMES = { P: "power", L: "loads", S: "shadowing", E: "environment" };

  async function cells(name) {
    if (cache.has(name)) return cache.get(name);
    const f = tables.files[name];
    const packed = Uint8Array.from(atob(f.cells), (ch) => ch.charCodeAt(0));
    const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("deflate"));
    const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
    const width = bytes.length / f.rows;
    const z = [];
    for (let r = 0; r < f.rows; r++) {
      const row = new Uint8Array(f.cols);
      for (let c = 0; c < f.cols; c++) row[c] = (bytes[r * width + (c >> 2)] >> ((c & 3) * 2)) & 3;
      z.push(row);
    }
    if (cache.size >= CACHE_MAX) cache.delete(cache.keys().next().value);
    cache.set(name, z);
    return z;
  }

  function describe(s) {
    if (!s) return "?";
    const word = s.mode === "autotrack" ? "autotracking (at " : (s.mode === "park" ? "parked at " :
      (s.joint.startsWith("sarj") ? "locked at " : "latched at "));
    return `${s.joint} ${word}a${String(s.angle).padStart(3, "0")}${s.mode === "autotrack" ? ")" : ""}`;
  }

  function stateTraces(entry, k, f) {
    const xa = k === 0 ? "x" : "x" + (k + 1), ya = k === 0 ? "y" : "y" + (k + 1);
    const out = [];
    const sarj = entry.sarj, bga = entry.bga;
    if (!sarj || !bga) return out;
    const line = { color: "#111", width: 2, dash: "dash" };
    const sweepHover = "autotrack sweep<extra></extra>";
    if (sarj.mode === "autotrack" && bga.mode === "autotrack") {
      out.push({ type: "scatter", mode: "lines", xaxis: xa, yaxis: ya, line, name: "autotrack sweep",
        x: [0, f.cols - 1, f.cols - 1, 0, 0], y: [0, 0, f.rows - 1, f.rows - 1, 0],
        hovertemplate: "both autotracking: the whole table<extra></extra>", meta: "sweep" });
    } else if (sarj.mode === "autotrack") {
      out.push({ type: "scatter", mode: "lines", xaxis: xa, yaxis: ya, line, name: "autotrack sweep",
        x: [bga.angle, bga.angle], y: [0, f.rows - 1], hovertemplate: sweepHover, meta: "sweep" });
    } else if (bga.mode === "autotrack") {
      out.push({ type: "scatter", mode: "lines", xaxis: xa, yaxis: ya, line, name: "autotrack sweep",
        x: [0, f.cols - 1], y: [sarj.angle, sarj.angle], hovertemplate: sweepHover, meta: "sweep" });
    }
    if (sarj.mode === "autotrack" || bga.mode === "autotrack") return out;
    out.push({ type: "scatter", mode: "markers", xaxis: xa, yaxis: ya, name: "planned state",
      x: [bga.angle], y: [sarj.angle], meta: "planned-state",
      marker: { symbol: "circle-open", size: 16, color: "#111", line: { width: 3 } },
      hovertemplate: `planned: ${describe(sarj)}, ${describe(bga)}<extra></extra>` });
    return out;
  }

  async function drawArray(array, entry, cfg) {
    const div = document.createElement("div");
    const head = document.createElement("p");
    head.className = "array-head";
    const colours = entry.colours || {};
    const cells4 = await Promise.all(["P", "L", "S", "E"].map((t) => cells(entry.tables[t])));
    const traces = [], layout = {
      height: 300, margin: { l: 50, r: 10, t: 30, b: 40 }, showlegend: false,
      grid: { rows: 1, columns: 4, pattern: "independent", xgap: 0.08 }, annotations: [],
      plot_bgcolor: "white",
    };
    ["P", "L", "S", "E"].forEach((t, k) => {
      const f = tables.files[entry.tables[t]];
      const xa = k === 0 ? "x" : "x" + (k + 1), ya = k === 0 ? "y" : "y" + (k + 1);
      traces.push({ type: "heatmap", z: cells4[k], zmin: 0, zmax: 2, colorscale: COLOURSCALE,
        showscale: false, xaxis: xa, yaxis: ya, meta: "table", name: entry.tables[t],
        hovertemplate: "SARJ %{y}°, BGA %{x}°: %{z}<extra>0 green, 1 yellow, 2 red</extra>" });
      traces.push(...stateTraces(entry, k, f));
      const axisKey = k === 0 ? "" : String(k + 1);
      layout["xaxis" + axisKey] = { range: [-0.5, f.cols - 0.5], title: { text: "BGA °" },
        tickvals: [0, 90, 180, 270], constrain: "domain" };
      layout["yaxis" + axisKey] = { range: [f.rows - 0.5, -0.5], title: { text: k === 0 ? "SARJ °" : "" },
        tickvals: [0, 90, 180, 270], scaleanchor: xa, constrain: "domain" };
      const judged = colours[t] ? ` — ${colours[t]}` : "";
      layout.annotations.push({ text: `<b>${array} ${TYPE_NAMES[t]}</b>${judged} <span style="color:#777">(${entry.tables[t]})</span>`,
        xref: xa + " domain", yref: ya + " domain", x: 0.5, y: 1.02, xanchor: "center",
        yanchor: "bottom", showarrow: false, font: { size: 12 } });
    });
    const red = Object.values(colours).includes("red");
    head.innerHTML = `<b>${array}</b>: ${describe(entry.sarj)}, ${describe(entry.bga)}` +
      (red ? ' <span class="bad">red</span>' : "");
    div.className = "array-plot";
    div.dataset.array = array;
    holder.append(head, div);
    await Plotly.newPlot(div, traces, layout, { displaylogo: false, responsive: true });
  }

  let drawing = Promise.resolve();
  function drawTables() {
    drawing = drawing.then(async () => {
      const cfg = tables.configurations[Number(select.value)];
      holder.querySelectorAll(".array-plot").forEach((d) => Plotly.purge(d));
      holder.replaceChildren();
      document.body.dataset.tables = "drawing";
      const side = sideSelect.value;
      status.textContent = `${cfg.start} – ${cfg.end}, ${cfg.attitude}, beta ${cfg.beta}°, ` +
        `thrusters ${cfg.thrusters}${cfg.contingency ? ", contingency" : ""}` +
        (cfg.findings.length ? `; findings: ${cfg.findings.join(", ")}` : "");
      for (const [array, entry] of Object.entries(cfg.arrays)) {
        if (side === "all" || entry.side === side) await drawArray(array, entry, cfg);
      }
      document.body.dataset.tables = "drawn:" + cfg.index + ":" + side;
    }).catch((err) => { status.textContent = "cannot draw the tables: " + err; throw err; });
    return drawing;
  }

  tables.configurations.forEach((c, i) => {
    const n = c.findings.length;
    const flag = n ? ` — ${n} finding${n > 1 ? "s" : ""}` : "";
    select.add(new Option(`${c.index}: ${c.start} ${c.event} ${c.name}${flag}`, String(i)));
  });
  const firstBad = tables.configurations.findIndex((c) => c.findings.length);
  select.value = String(Math.max(firstBad, 0));
  select.addEventListener("change", drawTables);
  sideSelect.addEventListener("change", drawTables);
  document.getElementById("config-prev").addEventListener("click", () => {
    select.value = String(Math.max(0, Number(select.value) - 1)); drawTables();
  });
  document.getElementById("config-next").addEventListener("click", () => {
    select.value = String(Math.min(tables.configurations.length - 1, Number(select.value) + 1));
    drawTables();
  });
  window.sacoplanReport = { drawTables, data };
  drawTables();
})();
