// The replay page in headless Chromium (called by replay/test.sh with the work directory, the
// browser's path and an optional `--screenshot`). Prints `ok`/`FAIL` lines and the figures;
// exits 1 when anything failed.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { chromium } = require("playwright-core");

const [work, executablePath, flag] = process.argv.slice(2);
let failed = 0;
const ok = (m) => console.log("ok   " + m);
const bad = (m) => { failed++; console.log("FAIL " + m); };
const check = (cond, m) => (cond ? ok(m) : bad(m));

function readTrace(file) {
  const recs = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.trim()).map((l) => JSON.parse(l));
  const header = recs[0];
  const byTime = (kind) => {
    const m = new Map();
    for (const r of recs) if (r.event === kind) m.set(r.t_ms, r);
    return m;
  };
  return { header, recs, poses: byTime("Poses"), programs: byTime("Programs") };
}

function expectedLabel(h, point) {
  const [s, b] = point;
  return h.states[s] + " / " + (b === null ? "idle" : h.behaviors[s][b]);
}

async function open(ctx, file) {
  const page = await ctx.newPage();
  const url = "file://" + path.resolve(file);
  const requests = [];
  page.on("request", (r) => requests.push(r.url()));
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => window.__replayReady === true, null, { timeout: 60000 });
  const loadMs = Date.now() - t0;
  return { page, url, requests, errors, loadMs };
}

// A real click on the canvas at robot r's drawn position.
async function clickRobot(page, r) {
  const s = await page.evaluate((r) => window.__replay.screen(r), r);
  const box = await page.$eval("#arena", (el) => { const b = el.getBoundingClientRect(); return { x: b.left, y: b.top }; });
  await page.mouse.click(box.x + s.x, box.y + s.y);
}

async function forager(ctx) {
  const tr = readTrace(path.join(work, "forager.jsonl"));
  const h = tr.header;
  const { page, url, requests, errors, loadMs } = await open(ctx, path.join(work, "forager.html"));
  const R = (expr, arg) => page.evaluate(expr, arg);
  check((await R(() => window.__replay.robots())) === h.robots && h.robots === 4, "forager: robot count " + h.robots);
  const info = await page.textContent("#info");
  check(info.includes("poses every 0.10 s") && !info.includes("decimated"), "forager: the header states the pose rate: " + info);
  const times = [...tr.poses.keys()];
  const chosen = [0.1, 0.45, 0.85].map((f) => times[Math.floor(f * (times.length - 1))]);
  for (const t of chosen) {
    const got = await R((t) => window.__replay.seek(t), t);
    check(got === t, "forager: seek to " + t + " ms shows " + got + " ms");
    const want = tr.poses.get(t).poses;
    const prog = tr.programs.get(t).programs;
    for (let r = 0; r < h.robots; r++) {
      const d = await R((r) => window.__replay.drawn(r), r);
      const [x, y, hd, tu] = want[r];
      const same = d && Math.abs(d.x - x) < 1e-9 && Math.abs(d.y - y) < 1e-9 && Math.abs(d.heading - hd) < 1e-9 && Math.abs(d.turret - (tu || 0)) < 1e-9;
      check(same, `forager: robot ${r} at ${t} ms drawn at (${d && d.x}, ${d && d.y}, ${d && d.heading}, turret ${d && d.turret}), trace (${x}, ${y}, ${hd}, turret ${tu})`);
      const lane = await R((r) => window.__replay.lane(r).label, r);
      check(lane === expectedLabel(h, prog[r]), `forager: robot ${r}'s lane at ${t} ms reads "${lane}", trace "${expectedLabel(h, prog[r])}"`);
    }
  }
  // Scrubbing and stepping, through the controls a user has.
  const dt = h.dt_ms;
  const target = 12345;
  await page.$eval("#scrub", (el, v) => { el.value = String(v); el.dispatchEvent(new Event("input")); }, target);
  let t = await R(() => window.__replay.time());
  check(t === Math.round(target / dt) * dt, `forager: scrubbing to ${target} ms shows ${t} ms (ticks of ${dt} ms)`);
  await page.click("#fwd");
  const t1 = await R(() => window.__replay.time());
  check(t1 === t + dt, `forager: one step forward moves the clock ${t} → ${t1} ms`);
  await page.click("#back"); await page.click("#back");
  const t2 = await R(() => window.__replay.time());
  check(t2 === t - dt, `forager: two steps back move it to ${t2} ms`);
  check((await page.textContent("#clock")).startsWith((t2 / 1000).toFixed(1) + " s"), "forager: the clock shows the time");
  // Clicking a robot selects it and the fragment keeps time and robot.
  await R(() => window.__replay.seek(60000));
  await clickRobot(page, 2);
  const where = await page.evaluate(() => [window.__replay.screen(2), window.__replay.selected()]);
  check(new URL(page.url()).hash === "#t=60000&r=2", "forager: a click on robot 2 selects it; the fragment is " + new URL(page.url()).hash + " (robot 2 drawn at " + JSON.stringify(where[0]) + ", selected " + where[1] + ")");
  const desc = await R(() => window.__replay.describe(2));
  check(desc.vars.length === h.vars.length && desc.state.length > 0, "forager: the panel has state " + desc.state + " and " + desc.vars.length + " vars");
  if (desc.pc >= 0) check(desc.source && desc.source.line > 0 && desc.source.text.length > 0, "forager: pc " + desc.pc + " is line " + (desc.source && desc.source.line) + ": " + (desc.source && desc.source.text));
  // A click on robot 3's lane at the cursor selects robot 3 at the same moment.
  const lanes = await page.$eval("#lanes", (el) => { const b = el.getBoundingClientRect(); return { x: b.left, y: b.top, w: b.width }; });
  const gutter = 130;
  await page.mouse.click(lanes.x + gutter + (lanes.w - gutter) / 2, lanes.y + 3 * 40 + 20);
  const lane = await R(() => [window.__replay.selected(), window.__replay.time()]);
  check(lane[0] === 3 && lane[1] === 60000, "forager: a click on robot 3's lane at the cursor selects it at " + lane[1] + " ms (selected " + lane[0] + ")");
  const g = await R(() => window.__replay.nextEvent("Grab"));
  // The selected robot's next grab first, else the team's.
  const firstGrab = tr.recs.find((r) => r.event === "Grab" && r.t_ms > 60000 && r.robot === 3) ||
    tr.recs.find((r) => r.event === "Grab" && r.t_ms > 60000);
  check(g && firstGrab && g.t === firstGrab.t_ms && g.robot === firstGrab.robot,
    "forager: robot 3's next grab after 60 s at " + (g && g.t) + " ms, trace " + (firstGrab && firstGrab.t_ms));
  // A shared moment opens where it was.
  const page2 = await ctx.newPage();
  await page2.goto(url + "#t=42000&r=1");
  await page2.waitForFunction(() => window.__replayReady === true);
  const at = await page2.evaluate(() => [window.__replay.time(), window.__replay.selected()]);
  check(at[0] === 42000 && at[1] === 1, "forager: #t=42000&r=1 opens at " + at[0] + " ms with robot " + at[1]);
  if (flag === "--screenshot") {
    await page2.setViewportSize({ width: 1200, height: 760 });
    await page2.evaluate(() => { window.__replay.seek(42000); });
    await page2.waitForTimeout(200);
    await page2.screenshot({ path: "docs/replay-forager.png" });
    ok("screenshot written to docs/replay-forager.png");
  }
  await page2.close();
  await page.bringToFront();
  await R(() => window.__replay.seek(0));
  await R(() => window.__replay.play(8));
  await page.waitForTimeout(1500);
  const fps = await R(() => window.__replay.fps());
  await R(() => window.__replay.pause());
  console.log(`forager: loaded in ${loadMs} ms, ${Math.round(fs.statSync(path.join(work, "forager.html")).size / 1024)} KiB, ${fps.toFixed(1)} frames/s at 8×`);
  const outside = requests.filter((u) => u !== url);
  check(outside.length === 0, "forager: no network request (" + requests.length + " request: the file itself)" + (outside.length ? " but " + outside.join(", ") : ""));
  check(errors.length === 0, "forager: no script error " + errors.join("; "));
}

async function counterexample(ctx) {
  const tr = readTrace(path.join(work, "cex.jsonl"));
  const { page, errors } = await open(ctx, path.join(work, "cex.html"));
  const R = (expr, arg) => page.evaluate(expr, arg);
  check((await R(() => window.__replay.robots())) === 1, "counterexample: one robot");
  const miss = tr.recs.find((r) => r.event === "DeadlineMiss");
  const got = await R(() => window.__replay.nextEvent("DeadlineMiss"));
  check(miss && got && got.t === miss.t_ms, "counterexample: next deadline miss at " + (got && got.t) + " ms, trace " + (miss && miss.t_ms));
  if (miss) {
    const prog = tr.programs.get(miss.t_ms).programs[0];
    const lane = await R(() => window.__replay.lane(0).label);
    check(lane === expectedLabel(tr.header, prog), `counterexample: lane at the miss reads "${lane}"`);
  }
  check(errors.length === 0, "counterexample: no script error " + errors.join("; "));
}

async function scale(ctx) {
  const file = path.join(work, "big.html");
  if (!fs.existsSync(file)) { console.log("scale: not run (REPLAY_SCALE=0)"); return; }
  const size = fs.statSync(file).size;
  const { page, loadMs, errors } = await open(ctx, file);
  const R = (expr, arg) => page.evaluate(expr, arg);
  const robots = await R(() => window.__replay.robots());
  const dec = await R(() => window.__replay.decimation());
  await R(() => window.__replay.seek(600000));
  await R(() => window.__replay.play(64));
  await page.waitForTimeout(3000);
  const fps = await R(() => window.__replay.fps());
  await R(() => window.__replay.pause());
  console.log(`scale: ${robots} robots × 3600 s: ${(size / 1048576).toFixed(1)} MiB page, poses decimated ×${dec}, ready in ${loadMs} ms, ${fps.toFixed(1)} frames/s at 64×`);
  check(robots === 100, "scale: 100 robots");
  const info = await page.textContent("#info");
  check(info.includes("poses every 0.20 s (decimated: every 2nd of 36000 pose records)"), "scale: the header states the decimation: " + info);
  // The bars (open < 3 s, >= 30 frames/s) are figures of a machine of its own; on a shared
  // CI machine a timing assertion would flake, so it fails only with REPLAY_STRICT=1 and
  // otherwise says loudly that a bar was missed.
  const bar = (ok, m) => (process.env.REPLAY_STRICT === "1" ? check(ok, m) : ok ? console.log("ok " + m) : console.log("WARNING (bar missed, not a failure without REPLAY_STRICT=1): " + m));
  bar(loadMs < 3000, "scale: opens in " + loadMs + " ms (< 3000)");
  bar(fps >= 30, "scale: plays at " + fps.toFixed(1) + " frames/s (>= 30)");
  check(errors.length === 0, "scale: no script error " + errors.join("; "));
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "mindartc-replay-profile-"));
  let ctx;
  try {
    ctx = await chromium.launchPersistentContext(profile, {
      executablePath,
      headless: true,
      viewport: { width: 1280, height: 800 },
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"],
    });
  } catch (e) {
    console.log("!!! SKIPPED: replay browser test: Chromium did not start: " + e.message.split("\n")[0]);
    process.exit(0);
  }
  try {
    await forager(ctx);
    await counterexample(ctx);
    await scale(ctx);
  } catch (e) {
    bad("browser test threw: " + (e && e.stack ? e.stack : e));
  } finally {
    await ctx.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  console.log(`replay: ${failed === 0 ? "all passed" : failed + " failed"}`);
  process.exit(failed === 0 ? 0 : 1);
})();
