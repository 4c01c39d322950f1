// SVG charts of the dashboard, drawn from the JSON API's objects. No
// libraries: each function clears an <svg> and draws into it.
"use strict";

const SimcovCharts = (() => {
  const NS = "http://www.w3.org/2000/svg";
  const ROLE_COLOURS = {
    explore: "#4e79a7", observe: "#f28e2b", auction: "#e15759", cover: "#59a14f",
  };
  const VARIANT_COLOURS = { AD: "#4e79a7", OB: "#f28e2b", SB: "#59a14f", FP: "#b07aa1" };

  // Colour of drone `id` (1..m) out of m: evenly spaced hues.
  function droneColour(id, m) {
    const hue = Math.round((360 * (id - 1)) / Math.max(m, 1));
    return `hsl(${hue}, 70%, 42%)`;
  }

  function el(parent, name, attrs = {}, text) {
    const node = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
    if (text !== undefined) node.textContent = text;
    parent.appendChild(node);
    return node;
  }

  function clear(svg, width, height) {
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    svg.setAttribute("width", width);
    svg.setAttribute("height", height);
    svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  }

  // "Nice" axis ticks between lo and hi.
  function ticks(lo, hi, count = 5) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / count;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((f) => f * mag).find((s) => s >= raw);
    const out = [];
    for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-9; t += step) out.push(+t.toFixed(10));
    return out;
  }

  function xAxis(svg, scale, lo, hi, y, label) {
    const g = el(svg, "g", { class: "axis" });
    el(g, "line", { x1: scale(lo), x2: scale(hi), y1: y, y2: y });
    for (const t of ticks(lo, hi)) {
      el(g, "line", { x1: scale(t), x2: scale(t), y1: y, y2: y + 4 });
      el(g, "text", { x: scale(t), y: y + 15, "text-anchor": "middle" }, String(t));
    }
    if (label) el(g, "text", { x: scale(hi), y: y + 28, "text-anchor": "end" }, label);
  }

  function yAxis(svg, scale, lo, hi, x, label) {
    const g = el(svg, "g", { class: "axis" });
    el(g, "line", { x1: x, x2: x, y1: scale(lo), y2: scale(hi) });
    for (const t of ticks(lo, hi)) {
      el(g, "line", { x1: x - 4, x2: x, y1: scale(t), y2: scale(t) });
      el(g, "text", { x: x - 6, y: scale(t) + 4, "text-anchor": "end" }, String(t));
    }
    if (label) el(g, "text", { x: x + 4, y: scale(hi) - 6 }, label);
  }

  // Top-down map (paper Fig. 1): area, buildings, obstacles, one path per
  // drone, the valid captures' partitions and the team's viewpoints.
  function drawMap(svg, mission, legend) {
    const size = 560;
    clear(svg, size, size);
    const scene = mission.scene;
    let xs = [], ys = [];
    if (scene) {
      xs = [-scene.size_x_m / 2, scene.size_x_m / 2];
      ys = [-scene.size_y_m / 2, scene.size_y_m / 2];
    }
    for (const s of mission.trajectories) { xs.push(s.x_m); ys.push(s.y_m); }
    if (xs.length === 0) { xs = [-1, 1]; ys = [-1, 1]; }
    const x0 = Math.min(...xs), x1 = Math.max(...xs);
    const y0 = Math.min(...ys), y1 = Math.max(...ys);
    const span = Math.max(x1 - x0, y1 - y0, 1);
    const pad = 24;
    const k = (size - 2 * pad) / span;
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    // World x east, y north; screen y grows down.
    const px = (x) => size / 2 + (x - cx) * k;
    const py = (y) => size / 2 - (y - cy) * k;
    const points = (poly) => poly.map(([x, y]) => `${px(x).toFixed(2)},${py(y).toFixed(2)}`).join(" ");

    el(svg, "rect", { x: 0, y: 0, width: size, height: size, fill: "#fbfcfd" });
    if (scene) {
      el(svg, "rect", {
        class: "area", x: px(-scene.size_x_m / 2), y: py(scene.size_y_m / 2),
        width: scene.size_x_m * k, height: scene.size_y_m * k,
        fill: "none", stroke: "#9aa3b0", "stroke-dasharray": "4 3",
      });
      for (const o of scene.obstacles || []) {
        el(svg, "polygon", { class: "obstacle", points: points(o.footprint_m), fill: "#59606b" });
      }
      for (const o of scene.objects || []) {
        el(svg, "polygon", {
          class: "building", "data-object": o.id, points: points(o.footprint_m),
          fill: "#c9ced6", stroke: "#6b7480",
        });
        const n = o.footprint_m.length;
        const mx = o.footprint_m.reduce((a, p) => a + p[0], 0) / n;
        const my = o.footprint_m.reduce((a, p) => a + p[1], 0) / n;
        el(svg, "text", { x: px(mx), y: py(my) + 4, "text-anchor": "middle", class: "label" },
          `${o.id} (${o.height_m} m)`);
      }
    }
    // Ground station.
    el(svg, "rect", { x: px(0) - 5, y: py(0) - 5, width: 10, height: 10, fill: "#222", class: "station" });

    const m = mission.drones;
    const byDrone = new Map();
    for (const s of mission.trajectories) {
      if (!byDrone.has(s.drone_id)) byDrone.set(s.drone_id, []);
      byDrone.get(s.drone_id).push(s);
    }
    for (const [id, samples] of [...byDrone.entries()].sort((a, b) => a[0] - b[0])) {
      samples.sort((a, b) => a.t_s - b.t_s);
      const d = samples.map((s, i) => `${i ? "L" : "M"}${px(s.x_m).toFixed(2)},${py(s.y_m).toFixed(2)}`).join("");
      el(svg, "path", {
        class: "trajectory", "data-drone": id, d, fill: "none",
        stroke: droneColour(id, m), "stroke-width": 1.6, "stroke-opacity": 0.85,
      });
    }
    let valid = 0, invalid = 0;
    for (const c of mission.captures) {
      if (!c.valid) { invalid++; continue; }
      valid++;
      const [a, b] = c.partition_corners_m;
      el(svg, "line", {
        class: "capture", x1: px(a[0]), y1: py(a[1]), x2: px(b[0]), y2: py(b[1]),
        stroke: "#111", "stroke-width": 3.5, "stroke-linecap": "round",
      });
      const mx = (a[0] + b[0]) / 2, my = (a[1] + b[1]) / 2;
      for (const v of c.positions_at_capture || []) {
        el(svg, "line", {
          class: "view-ray", x1: px(v.x_m), y1: py(v.y_m), x2: px(mx), y2: py(my),
          stroke: droneColour(v.drone_id, m), "stroke-width": 0.7, "stroke-dasharray": "2 2",
        });
        el(svg, "circle", {
          class: "viewpoint", "data-drone": v.drone_id, cx: px(v.x_m), cy: py(v.y_m), r: 3.2,
          fill: "#fff", stroke: droneColour(v.drone_id, m), "stroke-width": 1.6,
        });
      }
    }
    // Scale bar.
    const bar = ticks(0, span / 4, 1).pop() || 10;
    el(svg, "line", { x1: pad, x2: pad + bar * k, y1: size - 10, y2: size - 10, stroke: "#333", "stroke-width": 2 });
    el(svg, "text", { x: pad + bar * k + 4, y: size - 6 }, `${bar} m`);

    if (legend) {
      legend.textContent = "";
      for (const id of [...byDrone.keys()].sort((a, b) => a - b)) {
        const s = document.createElement("span");
        s.style.setProperty("--swatch", droneColour(id, m));
        s.textContent = `drone ${id}`;
        legend.appendChild(s);
      }
      const c = document.createElement("span");
      c.style.setProperty("--swatch", "#111");
      c.textContent = `${valid} valid captures (${invalid} rejected not drawn)`;
      legend.appendChild(c);
      if (!scene) {
        const n = document.createElement("span");
        n.style.setProperty("--swatch", "transparent");
        n.textContent = "no scene stored with this mission: buildings not drawn";
        legend.appendChild(n);
      }
    }
  }

  // Coverage timeline (paper Fig. 7a–d): one row per object, a bar from the
  // moment it was ready to be assigned until it was covered.
  function drawTimeline(svg, mission) {
    const objects = mission.objects;
    const rowH = 22, left = 90, right = 20, top = 10, width = 560;
    const height = top + objects.length * rowH + 40;
    clear(svg, width, height);
    const detected = objects.map((o) => o.detected_at_s).filter((t) => t !== null);
    const t0 = detected.length ? Math.min(...detected) : 0;
    const t1 = Math.max(mission.mission_time_s, t0 + 1);
    const sx = (t) => left + ((t - t0) / (t1 - t0)) * (width - left - right);
    const tick = mission.tick_s || 0.05;
    objects.forEach((o, i) => {
      const y = top + i * rowH;
      el(svg, "text", { x: left - 6, y: y + 14, "text-anchor": "end" }, o.id);
      if (o.ready_at_s !== null) {
        const end = o.covered_at_s !== null ? o.covered_at_s : mission.mission_time_s;
        el(svg, "rect", {
          class: "coverage-bar", "data-object": o.id, x: sx(o.ready_at_s), y: y + 3,
          width: Math.max(sx(end) - sx(o.ready_at_s), 1), height: rowH - 8,
          fill: o.covered_at_s !== null ? "#59a14f" : "#c7e0c2",
        });
      }
      if (o.detected_at_s !== null) {
        el(svg, "circle", { class: "detected", cx: sx(o.detected_at_s), cy: y + rowH / 2 - 1, r: 3, fill: "#333" });
      }
      for (const c of mission.captures) {
        if (!c.valid || c.object_id !== o.id) continue;
        const x = sx(c.tick * tick);
        el(svg, "line", { class: "capture-tick", x1: x, x2: x, y1: y + 3, y2: y + rowH - 5, stroke: "#1b3d18" });
      }
    });
    xAxis(svg, sx, Math.floor(t0), t1, top + objects.length * rowH + 2, "simulated s");
  }

  // Time per role per drone: one stacked bar per drone (paper Fig. 7e
  // shows its explore part).
  function drawRoles(svg, mission) {
    const drones = mission.drone_stats;
    const rowH = 20, left = 60, right = 20, top = 24, width = 560;
    const height = top + drones.length * rowH + 40;
    clear(svg, width, height);
    const roles = ["explore", "observe", "auction", "cover"];
    const total = Math.max(1, ...drones.map((d) => roles.reduce((a, r) => a + d[`${r}_s`], 0)));
    const sx = (t) => left + (t / total) * (width - left - right);
    roles.forEach((r, i) => {
      el(svg, "rect", { x: left + i * 90, y: 4, width: 10, height: 10, fill: ROLE_COLOURS[r] });
      el(svg, "text", { x: left + i * 90 + 14, y: 13 }, r);
    });
    drones.forEach((d, i) => {
      const y = top + i * rowH;
      el(svg, "text", { x: left - 6, y: y + 13, "text-anchor": "end" }, `drone ${d.id}`);
      let t = 0;
      for (const r of roles) {
        const s = d[`${r}_s`];
        if (s > 0) {
          const bar = el(svg, "rect", {
            class: "role-bar", "data-drone": d.id, "data-role": r,
            x: sx(t), y: y + 2, width: Math.max(sx(t + s) - sx(t), 0.5), height: rowH - 5,
            fill: ROLE_COLOURS[r],
          });
          el(bar, "title", {}, `drone ${d.id} ${r}: ${s.toFixed(1)} s`);
        }
        t += s;
      }
    });
    xAxis(svg, sx, 0, total, top + drones.length * rowH + 2, "simulated s");
  }

  // Grouped bars with ±std error bars (paper Fig. 6): groups along x, one
  // bar per series in each group. values[g][s] = {mean, stddev, n} or null.
  const MARK_COLOURS = { incomplete: "#c25e00", collision: "#b00020" };
  const MARK_LEGEND = {
    incomplete: "cell with missions that did not complete (bar: the completed ones)",
    collision: "cell with a collision",
  };

  // A cell's marker centred at (x, y): a triangle for missions that did not
  // complete, a diamond for collisions; `title` is its tooltip.
  function mark(svg, kind, x, y, title, attrs = {}) {
    const points = kind === "incomplete"
      ? [[x, y - 5], [x + 5, y + 4], [x - 5, y + 4]]
      : [[x, y - 5], [x + 5, y], [x, y + 5], [x - 5, y]];
    const p = el(svg, "polygon", {
      ...attrs, points: points.map((q) => q.join(",")).join(" "), fill: MARK_COLOURS[kind],
    });
    if (title) el(p, "title", {}, title);
    return p;
  }

  // Bars of mean ± std by group and series. `marks[i][j]`, when given,
  // holds {notCompleted, collided}: texts (empty for none) that put a
  // marker above the bar (or at the axis when it has no value) with a
  // legend line below the chart.
  function drawGroupedBars(svg, { groups, series, values, yLabel, groupLabel, colours, marks }) {
    const cellMarks = (i, j) => (marks && marks[i] && marks[i][j]) || {};
    const kinds = new Set();
    groups.forEach((g, i) => series.forEach((s, j) => {
      if (cellMarks(i, j).notCompleted) kinds.add("incomplete");
      if (cellMarks(i, j).collided) kinds.add("collision");
    }));
    const legendLines = ["incomplete", "collision"].filter((k) => kinds.has(k));
    const width = 460, left = 56, right = 12, top = 26, bottom = 40;
    const plotBottom = 280 - bottom;
    const height = 280 + 16 * legendLines.length;
    clear(svg, width, height);
    let hi = 0;
    for (const row of values) for (const v of row) if (v) hi = Math.max(hi, v.mean + v.stddev);
    hi = hi > 0 ? hi * (kinds.size ? 1.18 : 1.08) : 1;
    const sy = (v) => plotBottom - (v / hi) * (plotBottom - top);
    const gw = (width - left - right) / Math.max(groups.length, 1);
    const bw = (gw * 0.8) / Math.max(series.length, 1);
    yAxis(svg, sy, 0, hi, left, yLabel);
    series.forEach((s, j) => {
      el(svg, "rect", { x: left + j * 60, y: 4, width: 10, height: 10, fill: colours[s] || "#888" });
      el(svg, "text", { x: left + j * 60 + 14, y: 13 }, s);
    });
    groups.forEach((g, i) => {
      const gx = left + i * gw + gw * 0.1;
      el(svg, "text", { x: left + i * gw + gw / 2, y: plotBottom + 16, "text-anchor": "middle" }, `${groupLabel}${g}`);
      series.forEach((s, j) => {
        const v = values[i][j];
        const x = gx + j * bw;
        const m = cellMarks(i, j);
        let my = (v && v.n > 0 ? sy(v.mean + v.stddev) : sy(0)) - 8;
        const cell = { "data-series": s, "data-group": g };
        if (m.notCompleted) {
          mark(svg, "incomplete", x + bw * 0.45, my, m.notCompleted, { class: "incomplete-mark", ...cell });
          my -= 11;
        }
        if (m.collided) mark(svg, "collision", x + bw * 0.45, my, m.collided, { class: "collision-mark", ...cell });
        if (!v || v.n === 0) return;
        const bar = el(svg, "rect", {
          class: "stat-bar", "data-series": s, "data-group": g,
          x, y: sy(v.mean), width: bw * 0.9, height: sy(0) - sy(v.mean), fill: colours[s] || "#888",
        });
        el(bar, "title", {}, `${s} ${groupLabel}${g}: ${v.mean.toFixed(1)} ± ${v.stddev.toFixed(1)} (n=${v.n})`);
        const mid = x + bw * 0.45;
        el(svg, "line", { class: "error-bar", x1: mid, x2: mid, y1: sy(v.mean + v.stddev), y2: sy(Math.max(v.mean - v.stddev, 0)), stroke: "#222" });
        for (const e of [v.mean + v.stddev, Math.max(v.mean - v.stddev, 0)]) {
          el(svg, "line", { x1: mid - 3, x2: mid + 3, y1: sy(e), y2: sy(e), stroke: "#222" });
        }
      });
    });
    legendLines.forEach((kind, n) => {
      const y = 280 + 16 * n + 4;
      mark(svg, kind, left + 6, y - 4);
      el(svg, "text", { class: "mark-legend", x: left + 16, y }, MARK_LEGEND[kind]);
    });
  }

  return { droneColour, drawMap, drawTimeline, drawRoles, drawGroupedBars, VARIANT_COLOURS, el };
})();
