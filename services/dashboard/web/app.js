// The dashboard page: hash routes over the JSON API (/api/missions,
// /api/missions/{id}, /api/studies, /api/studies/{name}/summary).
//   #/missions?variant=AD&k=2&before=950  missions table (pages by cursor:
//                                         before=ID older, after=ID newer)
//   #/missions/17                         one mission
//   #/studies                             studies
//   #/studies/NAME                        one study's summary (Fig. 6)
"use strict";

(() => {
  const $ = (sel) => document.querySelector(sel);
  const C = SimcovCharts;
  const VARIANTS = ["AD", "OB", "SB", "FP"];
  const FILTERS = ["scenario", "variant", "k", "drones", "study", "since", "limit"];
  let sort = { key: null, dir: 1 };
  let page = null;  // last /api/missions answer

  function setStatus(text) { $("#status").textContent = text || ""; }

  async function api(path) {
    const res = await fetch(path, { headers: { Accept: "application/json" } });
    let body = null;
    try { body = await res.json(); } catch (e) { body = { error: `${res.status} ${res.statusText}` }; }
    if (!res.ok) {
      const what = body && body.error ? body.error : `HTTP ${res.status}`;
      throw new Error(res.status === 503 ? `database unavailable: ${what}` : what);
    }
    return body;
  }

  const fmt = (v, digits = 1) => (v === null || v === undefined ? "–" : Number(v).toFixed(digits));
  const pct = (v) => `${(100 * v).toFixed(1)} %`;
  const plural = (n, one, many) => `${n} ${n === 1 ? one : many}`;
  const STATUS_NOTES = {
    time_limit: "the simulated-time limit was reached first",
    incomplete_coverage: "the agents reported done; the truth says not everything is covered",
    failed: "a service or agent failed",
    interrupted: "stopped before its end",
  };
  const ENDS = [["time_limit", "time limit"], ["incomplete_coverage", "incomplete coverage"],
    ["failed", "failed"], ["interrupted", "interrupted"]];

  // What a study cell's (or a sum of cells') markers say: how many of its
  // missions did not complete and how they ended; its collisions.
  function notCompletedText(c) {
    if (c.completed === c.runs) return "";
    const ends = ENDS.filter(([k]) => c[k] > 0).map(([k, name]) => `${c[k]} ${name}`);
    return `${c.runs - c.completed} of ${plural(c.runs, "mission", "missions")} did not complete (${ends.join(", ")})`;
  }
  function collidedText(c) {
    if (!c.missions_with_collision) return "";
    return `${plural(c.collisions, "collision", "collisions")} in ${c.missions_with_collision} of ` +
      `${plural(c.runs, "mission", "missions")}, ${fmt(c.collision_s)} s in contact`;
  }
  const cellMarks = (c) => (c ? { notCompleted: notCompletedText(c), collided: collidedText(c) } : {});
  const COUNTS = ["runs", "completed", "time_limit", "incomplete_coverage", "failed", "interrupted",
    "missions_with_collision", "collisions", "collision_s", "separation_violations",
    "object_distance_violations"];
  function sumCells(cells) {
    const sum = {};
    for (const k of COUNTS) sum[k] = cells.reduce((a, c) => a + c[k], 0);
    return sum;
  }

  function show(view) {
    for (const id of ["missions", "mission", "studies", "study"]) {
      $(`#view-${id}`).hidden = id !== view;
    }
    $("#nav-missions").classList.toggle("active", view.startsWith("mission"));
    $("#nav-studies").classList.toggle("active", view.startsWith("stud"));
  }

  function cell(tr, text, cls) {
    const td = document.createElement("td");
    td.textContent = text;
    if (cls) td.className = cls;
    tr.appendChild(td);
    return td;
  }

  // ---- missions table ----------------------------------------------------

  function currentQuery() {
    const hash = location.hash.replace(/^#/, "");
    const q = hash.indexOf("?");
    return new URLSearchParams(q >= 0 ? hash.slice(q + 1) : "");
  }

  async function showMissions() {
    show("missions");
    const query = currentQuery();
    const form = $("#filters");
    for (const name of FILTERS) {
      form.elements[name].value = query.get(name) || (name === "limit" ? "50" : "");
    }
    const params = new URLSearchParams();
    for (const [k, v] of query) if (v !== "") params.set(k, v);
    if (params.has("since")) params.set("since", params.get("since"));
    try {
      page = await api(`/api/missions?${params}`);
      setStatus("");
    } catch (e) {
      page = null;
      setStatus(e.message);
      $("#missions-table tbody").textContent = "";
      $("#missions-count").textContent = "";
      return;
    }
    renderMissionRows();
  }

  function renderMissionRows() {
    const tbody = $("#missions-table tbody");
    tbody.textContent = "";
    const rows = page.missions.slice();
    if (sort.key) {
      const type = document.querySelector(`#missions-table th[data-key="${sort.key}"]`).dataset.type;
      rows.sort((a, b) => {
        const x = a[sort.key], y = b[sort.key];
        if (x === y) return 0;
        if (x === null) return 1;
        if (y === null) return -1;
        return (type === "number" ? x - y : String(x).localeCompare(String(y))) * sort.dir;
      });
    }
    for (const th of document.querySelectorAll("#missions-table th")) {
      th.classList.toggle("sorted-asc", th.dataset.key === sort.key && sort.dir > 0);
      th.classList.toggle("sorted-desc", th.dataset.key === sort.key && sort.dir < 0);
    }
    for (const m of rows) {
      const tr = document.createElement("tr");
      tr.className = "mission-row";
      tr.dataset.id = m.id;
      cell(tr, m.id);
      cell(tr, m.started_at.replace("T", " ").slice(0, 19), "text");
      cell(tr, m.scenario, "text");
      cell(tr, m.variant, "text");
      cell(tr, m.k);
      cell(tr, m.drones);
      cell(tr, m.seed);
      const status = cell(tr, m.status, m.status === "completed" ? "text" : "text status-other");
      if (STATUS_NOTES[m.status]) status.title = STATUS_NOTES[m.status];
      cell(tr, fmt(m.mission_time_s));
      cell(tr, pct(m.coverage_fraction));
      cell(tr, fmt(m.mean_delta_px_per_m));
      cell(tr, m.collisions, m.collisions > 0 ? "unsafe" : "");
      cell(tr, fmt(m.collision_s));
      cell(tr, m.separation_violations);
      cell(tr, m.object_distance_violations);
      cell(tr, fmt(m.wall_time_s, 2));
      cell(tr, m.study === null ? "–" : (m.run_index === null ? m.study : `${m.study} #${m.run_index}`), "text");
      tr.addEventListener("click", () => { location.hash = `#/missions/${m.id}`; });
      tbody.appendChild(tr);
    }
    const first = page.missions.length ? page.offset + 1 : 0;
    const last = page.offset + page.missions.length;
    $("#missions-count").textContent =
      `${first}–${last} of ${page.total} matching missions (newest first; click a heading to sort this page)`;
    $("#page-info").textContent = `page ${Math.floor(page.offset / page.limit) + 1} of ${Math.max(1, Math.ceil(page.total / page.limit))}`;
    $("#page-prev").disabled = page.offset === 0;
    $("#page-next").disabled = page.next_before === null;
  }

  function goMissions(changes) {
    const q = currentQuery();
    for (const [k, v] of Object.entries(changes)) {
      if (v === "" || v === null || v === undefined) q.delete(k); else q.set(k, v);
    }
    const s = q.toString();
    location.hash = s ? `#/missions?${s}` : "#/missions";
  }

  $("#filters").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const form = ev.target;
    const changes = { offset: "", before: "", after: "" };
    for (const name of FILTERS) changes[name] = form.elements[name].value.trim();
    if (changes.limit === "50") changes.limit = "";
    goMissions(changes);
  });
  $("#filters").addEventListener("reset", () => { setTimeout(() => { location.hash = "#/missions"; }, 0); });
  // Pages by cursor (the API's next_before / prev_after): the same cost on
  // page 100 as on page 1. Going back to the first page drops the cursor,
  // so it shows the newest missions, including any stored meanwhile.
  $("#page-prev").addEventListener("click", () => {
    const first = page.offset <= page.limit || page.prev_after === null;
    goMissions({ offset: "", before: "", after: first ? "" : page.prev_after });
  });
  $("#page-next").addEventListener("click", () => {
    goMissions({ offset: "", after: "", before: page.next_before });
  });
  for (const th of document.querySelectorAll("#missions-table th")) {
    th.addEventListener("click", () => {
      sort = { key: th.dataset.key, dir: sort.key === th.dataset.key ? -sort.dir : 1 };
      if (page) renderMissionRows();
    });
  }

  // ---- one mission -------------------------------------------------------

  async function showMission(id) {
    show("mission");
    $("#mission-title").textContent = `Mission ${id}`;
    let m;
    try {
      m = await api(`/api/missions/${encodeURIComponent(id)}`);
      setStatus("");
    } catch (e) {
      setStatus(e.message);
      return;
    }
    $("#mission-title").textContent =
      `Mission ${m.id}: scenario ${m.scenario}, ${m.variant}, k = ${m.k}, m = ${m.drones}, seed ${m.seed}`;
    const facts = $("#mission-facts");
    facts.textContent = "";
    const add = (k, v) => {
      const div = document.createElement("div");
      const dt = document.createElement("dt");
      const dd = document.createElement("dd");
      dt.textContent = k;
      dd.textContent = v;
      div.append(dt, dd);
      facts.appendChild(div);
    };
    add("status", STATUS_NOTES[m.status] ? `${m.status} (${STATUS_NOTES[m.status]})` : m.status);
    add("mission time", `${fmt(m.mission_time_s)} s`);
    add("agents done", m.agents_done_at_s === null ? "– (ended otherwise)" : `${fmt(m.agents_done_at_s)} s`);
    add("coverage", pct(m.coverage_fraction));
    add("δ achieved (true surfaces)", m.mean_delta_px_per_m === null ? "–" : `${fmt(m.mean_delta_px_per_m)} px/m`);
    add("δ planned", m.planned_delta_px_per_m === null ? "–" : `${fmt(m.planned_delta_px_per_m)} px/m`);
    add("captures", `${m.captures.filter((c) => c.valid).length} valid / ${m.captures.length}`);
    add("messages", `${m.messages.sent} sent, ${m.messages.dropped} dropped`);
    add("collisions", m.collisions);
    add("time in contact", `${fmt(m.collision_s)} s`);
    add("separation violations (< 3 m)", m.separation_violations);
    add("object-distance violations (< 3 m)", m.object_distance_violations);
    add("wall time", `${fmt(m.wall_time_s, 2)} s (${fmt(m.sim_speed_factor, 0)}× real time)`);
    add("started", m.started_at);
    add("study", m.study === null ? "–" : `${m.study}${m.run_index === null ? "" : ` #${m.run_index}`}`);
    add("uid", m.uid);
    C.drawMap($("#map"), m, $("#map-legend"));
    C.drawTimeline($("#timeline"), m);
    C.drawRoles($("#roles"), m);
  }

  // ---- studies -----------------------------------------------------------

  async function showStudies() {
    show("studies");
    let body;
    try {
      body = await api("/api/studies");
      setStatus("");
    } catch (e) {
      setStatus(e.message);
      return;
    }
    const tbody = $("#studies-table tbody");
    tbody.textContent = "";
    for (const s of body.studies) {
      const tr = document.createElement("tr");
      const a = document.createElement("a");
      a.href = `#/studies/${encodeURIComponent(s.name)}`;
      a.textContent = s.name;
      cell(tr, "", "text").appendChild(a);
      cell(tr, s.created_at.replace("T", " ").slice(0, 19), "text");
      cell(tr, s.missions);
      cell(tr, s.completed);
      tbody.appendChild(tr);
    }
    if (!body.studies.length) {
      const tr = document.createElement("tr");
      cell(tr, "no studies stored yet (simcov sweep makes them)", "text").colSpan = 4;
      tbody.appendChild(tr);
    }
  }

  async function showStudy(name) {
    show("study");
    $("#study-title").textContent = `Study ${name}`;
    let s;
    try {
      s = await api(`/api/studies/${encodeURIComponent(name)}/summary`);
      setStatus("");
    } catch (e) {
      setStatus(e.message);
      return;
    }
    const ms = [...new Set(s.cells.map((c) => c.drones))].sort((a, b) => a - b);
    const select = $("#study-m");
    const wanted = Number(select.dataset.study === name ? select.value : NaN);
    select.textContent = "";
    for (const m of ms) {
      const o = document.createElement("option");
      o.value = m;
      o.textContent = m;
      select.appendChild(o);
    }
    // Default: the m with the most cells.
    const count = (m) => s.cells.filter((c) => c.drones === m).length;
    select.value = ms.includes(wanted) ? wanted : ms.reduce((a, b) => (count(b) > count(a) ? b : a), ms[0]);
    select.dataset.study = name;
    select.onchange = () => drawStudy(s, Number(select.value));
    drawStudy(s, Number(select.value));
  }

  function drawStudy(s, m) {
    const holder = $("#study-charts");
    holder.textContent = "";
    const scenarios = [...new Set(s.cells.map((c) => c.scenario))].sort();
    for (const scenario of scenarios) {
      const cells = s.cells.filter((c) => c.scenario === scenario && c.drones === m);
      const ks = [...new Set(cells.map((c) => c.k))].sort((a, b) => a - b);
      const series = VARIANTS.filter((v) => cells.some((c) => c.variant === v));
      const fig = document.createElement("figure");
      const cap = document.createElement("figcaption");
      cap.textContent = `Scenario ${scenario}, m = ${m}: mission time (mean ± std over completed missions, s) by variant and k`;
      const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
      svg.classList.add("study-chart");
      svg.dataset.scenario = scenario;
      fig.append(cap, svg);
      holder.appendChild(fig);
      const find = (k, v) => cells.find((x) => x.k === k && x.variant === v);
      C.drawGroupedBars(svg, {
        groups: ks, series, groupLabel: "k=", yLabel: "mission time (s)", colours: C.VARIANT_COLOURS,
        values: ks.map((k) => series.map((v) => {
          const c = find(k, v);
          return c ? c.mission_time_s : null;
        })),
        marks: ks.map((k) => series.map((v) => cellMarks(find(k, v)))),
      });
    }
    // δ by variant over every cell of the study (all m), each variant's
    // cells summed for its markers.
    const variants = VARIANTS.filter((v) => s.cells.some((c) => c.variant === v));
    const delta = (v) => s.delta_by_variant.find((d) => d.variant === v);
    C.drawGroupedBars($("#delta-chart"), {
      groups: [""], series: variants, groupLabel: "all runs", yLabel: "δ (px/m)", colours: C.VARIANT_COLOURS,
      values: [variants.map((v) => (delta(v) ? delta(v).mean_delta_px_per_m : null))],
      marks: [variants.map((v) => cellMarks(sumCells(s.cells.filter((c) => c.variant === v))))],
    });
    const tbody = $("#study-cells tbody");
    tbody.textContent = "";
    for (const c of s.cells) {
      const tr = document.createElement("tr");
      cell(tr, c.scenario, "text");
      cell(tr, c.variant, "text");
      cell(tr, c.k);
      cell(tr, c.drones);
      cell(tr, c.runs);
      cell(tr, c.completed);
      cell(tr, c.time_limit);
      cell(tr, c.incomplete_coverage);
      cell(tr, c.failed);
      cell(tr, c.interrupted);
      const stat = (v) => (v.n === 0 ? "–" : `${fmt(v.mean)} ± ${fmt(v.stddev)} (n=${v.n})`);
      cell(tr, stat(c.mission_time_s));
      cell(tr, stat(c.mean_delta_px_per_m));
      cell(tr, c.missions_with_collision, c.missions_with_collision > 0 ? "unsafe" : "");
      cell(tr, c.collisions);
      cell(tr, fmt(c.collision_s));
      cell(tr, c.separation_violations);
      cell(tr, c.object_distance_violations);
      tbody.appendChild(tr);
    }
  }

  // ---- routing -----------------------------------------------------------

  function route() {
    const hash = location.hash.replace(/^#/, "") || "/missions";
    const path = hash.split("?")[0];
    let match;
    if ((match = path.match(/^\/missions\/(\d+)$/))) return showMission(match[1]);
    if ((match = path.match(/^\/studies\/(.+)$/))) return showStudy(decodeURIComponent(match[1]));
    if (path === "/studies") return showStudies();
    return showMissions();
  }
  window.addEventListener("hashchange", route);
  route();
})();
