// The dashboard in a real browser (Debian's headless Chromium driven by
// playwright-core): the table lists the stored missions, a filter narrows
// them, sorting and paging work, a mission view draws the map with one path
// per drone, the coverage timeline and the role bars, and a study view draws
// its charts. Screenshots go to the directory in $SCREENSHOT_DIR (default
// the current one).
//
//   DASHBOARD_URL=http://127.0.0.1:8080 EXPECT_MISSIONS=13 REAL_MISSION_ID=13 \
//     node tests/browser/dashboard.test.mjs
import assert from "node:assert/strict";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";

const url = process.env.DASHBOARD_URL;
const expected = Number(process.env.EXPECT_MISSIONS || "0");
// A mission flown by `simcov run` (the newest): the mission view is checked on it.
const realMission = process.env.REAL_MISSION_ID ? Number(process.env.REAL_MISSION_ID) : null;
const shots = process.env.SCREENSHOT_DIR || ".";
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";
if (!url) {
  console.error("DASHBOARD_URL must name the dashboard, e.g. http://127.0.0.1:8080");
  process.exit(2);
}

const profile = mkdtempSync(join(tmpdir(), "simcov-chromium-"));
// A fresh profile directory (playwright passes it as --user-data-dir).
const browser = await chromium.launchPersistentContext(profile, {
  executablePath,
  headless: true,
  viewport: { width: 1400, height: 1300 },
  args: [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
  ],
});
const failures = [];
let step = "start";
try {
  const page = await browser.newPage();
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") pageErrors.push(m.text()); });
  const rows = () => page.locator("#missions-table tbody tr.mission-row");
  const columnTexts = async (index) =>
    page.$$eval(`#missions-table tbody tr.mission-row td:nth-child(${index})`,
      (tds) => tds.map((td) => td.textContent));

  step = "the table lists every stored mission";
  await page.goto(`${url}/`);
  await page.waitForSelector("#missions-table tbody tr.mission-row");
  const total = await rows().count();
  if (expected) assert.equal(total, expected, "rows in the table");
  assert.match(await page.textContent("#missions-count"), new RegExp(`of ${total} matching`));
  const ids = (await columnTexts(1)).map(Number);
  assert.deepEqual(ids, [...ids].sort((a, b) => b - a), "newest first");
  await page.screenshot({ path: join(shots, "dashboard-missions.png"), fullPage: true });

  step = "the table shows how each mission ended and its safety figures";
  const listed = await page.evaluate(async () => (await fetch("/api/missions")).json());
  const byId = new Map(listed.missions.map((m) => [String(m.id), m]));
  const shownIds = await columnTexts(1);
  const column = async (index) => (await columnTexts(index)).map((t, i) => [byId.get(shownIds[i]), t]);
  for (const [m, text] of await column(8)) assert.equal(text, m.status, `status of ${m.id}`);
  for (const [m, text] of await column(12)) assert.equal(Number(text), m.collisions, `collisions of ${m.id}`);
  for (const [m, text] of await column(13)) assert.equal(text, m.collision_s.toFixed(1), `contact of ${m.id}`);
  for (const [m, text] of await column(14)) {
    assert.equal(Number(text), m.separation_violations, `separation violations of ${m.id}`);
  }
  for (const [m, text] of await column(15)) {
    assert.equal(Number(text), m.object_distance_violations, `object-distance violations of ${m.id}`);
  }
  if (expected) {
    // The sample missions include one that ended with incomplete coverage.
    assert.ok((await columnTexts(8)).includes("incomplete_coverage"), "an incomplete_coverage row");
  }

  step = "a variant filter narrows the table";
  await page.selectOption("#filters select[name=variant]", "AD");
  await page.click("#filters button[type=submit]");
  await page.waitForFunction(() => location.hash.includes("variant=AD"));
  await page.waitForFunction((n) =>
    document.querySelectorAll("#missions-table tbody tr.mission-row").length < n, total);
  const variants = await columnTexts(4);
  assert.ok(variants.length >= 1 && variants.length < total, `AD rows: ${variants.length}`);
  assert.ok(variants.every((v) => v === "AD"), `variants after filtering: ${variants}`);
  assert.match(await page.textContent("#missions-count"), new RegExp(`of ${variants.length} matching`));

  step = "clearing the filter and sorting by mission time";
  await page.click("#filters button[type=reset]");
  await page.waitForFunction((n) =>
    document.querySelectorAll("#missions-table tbody tr.mission-row").length === n, total);
  await page.click('#missions-table th[data-key="mission_time_s"]');
  const times = (await columnTexts(9)).map(Number);
  assert.deepEqual(times, [...times].sort((a, b) => a - b), "ascending mission time");
  await page.click('#missions-table th[data-key="mission_time_s"]');
  const down = (await columnTexts(9)).map(Number);
  assert.deepEqual(down, [...times].reverse(), "descending mission time");

  step = "pages (by cursor)";
  // (The page may still be sorted by another column: cursors are ids.)
  const oldest = (ids) => Math.min(...ids.map(Number));
  const newest = (ids) => Math.max(...ids.map(Number));
  await page.goto(`${url}/#/missions?limit=5`);
  await page.waitForFunction(() =>
    document.querySelectorAll("#missions-table tbody tr.mission-row").length === 5);
  const firstPage = await columnTexts(1);
  await page.click("#page-next");
  await page.waitForFunction((last) => location.hash.includes(`before=${last}`),
    oldest(firstPage));
  await page.waitForFunction((first) =>
    document.querySelector("#missions-table tbody tr.mission-row td")?.textContent !== first, firstPage[0]);
  const secondPage = await columnTexts(1);
  assert.ok(secondPage.every((id) => !firstPage.includes(id)), "second page holds other missions");
  assert.ok(newest(secondPage) < oldest(firstPage), "older on page 2");
  assert.match(await page.textContent("#missions-count"), new RegExp(`^6–${5 + secondPage.length} of ${total} `));
  if (total > 10) {
    await page.click("#page-next");
    await page.waitForFunction((last) => location.hash.includes(`before=${last}`),
      oldest(secondPage));
    await page.waitForFunction(() => /^11–/.test(document.querySelector("#missions-count").textContent));
    const thirdPage = await columnTexts(1);
    assert.ok(newest(thirdPage) < oldest(secondPage), "older on page 3");
    await page.click("#page-prev");
    await page.waitForFunction((first) => location.hash.includes(`after=${first}`), newest(thirdPage));
    await page.waitForFunction(() => /^6–/.test(document.querySelector("#missions-count").textContent));
    assert.deepEqual(await columnTexts(1), secondPage, "back to page 2");
  }
  await page.click("#page-prev");
  await page.waitForFunction(() => /^1–5 of/.test(document.querySelector("#missions-count").textContent));
  assert.deepEqual(await columnTexts(1), firstPage, "back to the first page");
  assert.ok(!(await page.evaluate(() => location.hash)).includes("after="), "the first page has no cursor");
  assert.equal(await page.isDisabled("#page-prev"), true, "no newer page than the first");

  step = "a mission view draws the map, the timeline and the role bars";
  await page.goto(`${url}/#/missions`);
  await page.waitForSelector("#missions-table tbody tr.mission-row");
  if (realMission !== null) {
    assert.equal(Number(await rows().first().getAttribute("data-id")), realMission,
      "the flown mission is the newest row");
  }
  await rows().first().click();
  await page.waitForSelector("#map path.trajectory");
  const mission = await page.evaluate(async () => {
    const id = location.hash.split("/").pop();
    return (await fetch(`/api/missions/${id}`)).json();
  });
  if (realMission !== null) {
    assert.equal(mission.id, realMission, "the mission view shows the flown mission");
    assert.ok(mission.scene && mission.scene.objects.length > 0, "the flown mission carries its scene");
  }
  const paths = await page.$$eval("#map path.trajectory", (ps) => ps.map((p) => ({
    drone: p.getAttribute("data-drone"), stroke: p.getAttribute("stroke"), d: p.getAttribute("d"),
  })));
  assert.equal(paths.length, mission.drones, "one path per drone");
  assert.equal(new Set(paths.map((p) => p.stroke)).size, mission.drones, "a colour per drone");
  assert.ok(paths.every((p) => p.d.split("L").length > 10), "paths have their samples");
  for (const p of paths) {
    const samples = mission.trajectories.filter((t) => String(t.drone_id) === p.drone).length;
    assert.equal(p.d.split("L").length, samples, `drone ${p.drone}: a vertex per trajectory sample`);
  }
  if (mission.scene) {
    assert.equal(await page.locator("#map polygon.building").count(), mission.scene.objects.length,
      "one polygon per building");
  }
  const validCaptures = mission.captures.filter((c) => c.valid).length;
  assert.equal(await page.locator("#map line.capture").count(), validCaptures, "valid captures drawn");
  assert.ok(await page.locator("#map circle.viewpoint").count() >= validCaptures, "viewpoints drawn");
  const readyObjects = mission.objects.filter((o) => o.ready_at_s !== null).length;
  assert.equal(await page.locator("#timeline rect.coverage-bar").count(), readyObjects,
    "a coverage bar per ready object");
  const facts = await page.$$eval("#mission-facts div", (ds) =>
    Object.fromEntries(ds.map((d) => [d.querySelector("dt").textContent, d.querySelector("dd").textContent])));
  assert.equal(Number(facts["collisions"]), mission.collisions, "collisions fact");
  assert.equal(facts["time in contact"], `${mission.collision_s.toFixed(1)} s`, "contact time fact");
  assert.equal(Number(facts["separation violations (< 3 m)"]), mission.separation_violations,
    "separation violations fact");
  assert.equal(Number(facts["object-distance violations (< 3 m)"]), mission.object_distance_violations,
    "object-distance violations fact");
  assert.ok(facts["status"].startsWith(mission.status), `status fact: ${facts["status"]}`);
  assert.ok("agents done" in facts && "δ planned" in facts, "done time and planned δ facts");
  const roleDrones = await page.$$eval("#roles rect.role-bar", (rs) =>
    [...new Set(rs.map((r) => r.getAttribute("data-drone")))]);
  assert.equal(roleDrones.length, mission.drones, "role bars for every drone");
  await page.screenshot({ path: join(shots, "dashboard-mission.png"), fullPage: true });

  step = "a study view draws Fig. 6 style charts";
  await page.goto(`${url}/#/studies`);
  await page.waitForSelector("#studies-table tbody a");
  await page.locator("#studies-table tbody a").first().click();
  await page.waitForSelector("svg.study-chart rect.stat-bar");
  const summary = await page.evaluate(async () => {
    const name = decodeURIComponent(location.hash.split("/").pop());
    return (await fetch(`/api/studies/${encodeURIComponent(name)}/summary`)).json();
  });
  const m = Number(await page.inputValue("#study-m"));
  const cellsAtM = summary.cells.filter((c) => c.drones === m && c.mission_time_s.n > 0).length;
  assert.equal(await page.locator("svg.study-chart rect.stat-bar").count(), cellsAtM,
    "a bar per (scenario, variant, k) cell");
  assert.equal(await page.locator("#delta-chart rect.stat-bar").count(),
    summary.delta_by_variant.filter((d) => d.mean_delta_px_per_m.n > 0).length, "δ per variant");
  // Cells whose missions did not all complete, or had a collision, are marked.
  const atM = summary.cells.filter((c) => c.drones === m);
  assert.equal(await page.locator("svg.study-chart polygon.incomplete-mark").count(),
    atM.filter((c) => c.completed < c.runs).length, "a marker per cell that did not all complete");
  assert.equal(await page.locator("svg.study-chart polygon.collision-mark").count(),
    atM.filter((c) => c.missions_with_collision > 0).length, "a marker per cell with a collision");
  if (atM.some((c) => c.completed < c.runs)) {
    assert.ok((await page.locator("svg.study-chart text.mark-legend").count()) >= 1, "a legend line");
  }
  const cellRows = await page.$$eval("#study-cells tbody tr", (trs) =>
    trs.map((tr) => [...tr.querySelectorAll("td")].map((td) => td.textContent)));
  assert.equal(cellRows.length, summary.cells.length, "a table row per cell");
  summary.cells.forEach((c, i) => {
    const row = cellRows[i];
    assert.deepEqual(row.slice(4, 10).map(Number),
      [c.runs, c.completed, c.time_limit, c.incomplete_coverage, c.failed, c.interrupted], `ends of cell ${i}`);
    assert.deepEqual([row[12], row[13], row[15], row[16]].map(Number),
      [c.missions_with_collision, c.collisions, c.separation_violations, c.object_distance_violations],
      `safety of cell ${i}`);
  });
  await page.screenshot({ path: join(shots, "dashboard-study.png"), fullPage: true });

  step = "no script errors";
  assert.deepEqual(pageErrors, [], "errors in the page");
} catch (e) {
  failures.push(`${step}: ${e.message}`);
} finally {
  await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
if (failures.length) {
  console.error(`FAILED ${failures.join("\n")}`);
  process.exit(1);
}
console.log(`dashboard browser test passed; screenshots in ${shots}`);
