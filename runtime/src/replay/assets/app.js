// app.js — the page: reads the embedded run, wires the controls (play, speed, scrub, step,
// jump to the next event of a kind), keeps time and the selected robot in the URL fragment,
// fills the panel, and exposes what it drew as window.__replay for tests.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const t0 = performance.now();
  const data = JSON.parse($("replay-data").textContent);
  const tParsed = performance.now();
  const M = buildModel(data);
  const tModel = performance.now();
  const S = { t: 0, sel: -1, playing: false, speed: 1, show: { ir: false, fov: false, trails: true } };
  const hasArena = !!(data.scenario && data.scenario.arena) && M.frames > 0;
  const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64];
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  const fmtT = (ms) => (ms / 1000).toFixed(1) + " s";
  const ordinal = (k) => k + (k % 10 === 1 && k % 100 !== 11 ? "st" : k % 10 === 2 && k % 100 !== 12 ? "nd" : k % 10 === 3 && k % 100 !== 13 ? "rd" : "th");
  const snap = (ms) => Math.max(0, Math.min(M.end, Math.round(ms / M.dt) * M.dt));

  // Header: what ran, and at what pose rate it is shown.
  $("title").textContent = (data.program || "program") + " on " + (data.platform || "?");
  const rate = M.frames > 0
    ? "poses every " + (M.poseEveryMs / 1000).toFixed(2) + " s" +
      (data.poses.decimation > 1 ? " (decimated: every " + ordinal(data.poses.decimation) + " of " + data.poses.pose_records + " pose records)" : "")
    : "no poses";
  $("info").textContent = M.robots + " robot" + (M.robots === 1 ? "" : "s") +
    (data.seed !== null && data.seed !== undefined ? ", seed " + data.seed : "") +
    (data.layout ? ", " + data.layout + " targets" : "") +
    (data.script ? ", scripted by " + data.script.path : "") +
    ", " + fmtT(M.end) + ", tick " + M.dt + " ms, " + rate;
  document.title = $("title").textContent + " — replay";

  const redraw = () => { S.dirty = true; };
  const select = (r) => { S.sel = r; if (r >= 0) lanes.scrollTo(r); writeHash(); panel(); redraw(); };
  const seek = (ms) => { S.t = snap(ms); S.acc = 0; writeHash(); panel(); redraw(); };
  const opts = { redraw: redraw, select: select, seek: seek, time: () => S.t };
  const arena = hasArena ? new Arena($("arena"), M, opts) : null;
  if (!hasArena) { $("arena").style.display = "none"; $("legend").style.display = "none"; $("noarena").style.display = "block"; }
  const lanes = new Lanes($("lanes"), M, opts);

  // Legend.
  const sw = (c, round) => '<span class="sw' + (round ? " round" : "") + '" style="background:' + c + '"></span>';
  let lg = M.states.map((s, i) => sw(stateColor(i), true) + esc(s)).join("<br>");
  if (hasArena) {
    lg += "<br>" + sw(TARGET_COLOR, true) + "target" + "<br>" + sw("rgba(44,160,44,0.3)", true) + "home";
    lg += "<br>" + (data.scenario.landmarks || []).map((l) => sw(CSS_COLORS[l.color] || "#000") + esc(l.color) + " landmark").join("<br>");
    $("legend").innerHTML = lg;
  }
  $("lanes-legend").innerHTML = "lane: " + sw(stateColor(0)) + "state (top) · behavior holding the robot · " +
    M.devices.map((d, i) => sw(DEV_COLORS[i % DEV_COLORS.length]) + esc(d) + " held").join(" ") +
    " · " + sw("rgba(214,39,40,0.55)") + "waits for a lock · ▼ preempted · " + sw("#d62728") + "deadline miss (◆) / priority inversion · × collision · " +
    sw(TARGET_COLOR, true) + "grab " + sw("#2ca02c", true) + "drop · wheel: scroll robots, shift+wheel: zoom time";

  // Controls.
  for (const s of SPEEDS) { const o = document.createElement("option"); o.value = s; o.textContent = s + "×"; if (s === 1) o.selected = true; $("speed").appendChild(o); }
  $("scrub").max = String(M.end); $("scrub").step = String(M.dt);
  $("scrub").addEventListener("input", () => seek(Number($("scrub").value)));
  $("speed").addEventListener("change", () => { S.speed = Number($("speed").value); });
  const play = (on) => { S.playing = on; $("play").textContent = on ? "❚❚" : "▶"; S.last = performance.now(); S.acc = 0; if (!on) { S.t = snap(S.t); writeHash(); panel(); } redraw(); };
  $("play").addEventListener("click", () => play(!S.playing));
  const step = (n) => { play(false); seek(Math.floor(S.t / M.dt) * M.dt + n * M.dt); };
  $("back").addEventListener("click", () => step(-1));
  $("fwd").addEventListener("click", () => step(1));
  // The first event of a kind after the clock: the selected robot's, else any robot's.
  // Collisions of a crowded team are not in the team's marks: then each robot's own list is
  // searched (decoding it if needed), the selected robot first.
  const nextInRobots = (kind) => {
    const order = S.sel >= 0 ? [S.sel] : [];
    for (let r = 0; r < M.robots; r++) if (r !== S.sel) order.push(r);
    let best = null;
    for (const r of order) {
      const E = M.robotEvents(r);
      for (let i = Math.max(0, lastAtOrBefore(E.times, S.t)); i < E.list.length; i++) {
        const x = E.list[i];
        if (x.t > S.t && x.k === kind) { if (!best || x.t < best.t) best = x; break; }
      }
      if (best && r === S.sel) break;
    }
    return best;
  };
  const nextEvent = (kind) => {
    const list = M.byKind[kind] || [];
    const e = kind === "Collision" && data.collision_marks === false
      ? nextInRobots(kind)
      : list.find((x) => x.t > S.t && (S.sel < 0 || S.sel === x.r || (kind === "Collision" && x.a[0] === S.sel))) || list.find((x) => x.t > S.t);
    if (!e) return null;
    play(false); S.sel = e.r; lanes.scrollTo(e.r); seek(e.t);
    return { t: e.t, robot: e.r };
  };
  $("next-miss").addEventListener("click", () => nextEvent("DeadlineMiss"));
  $("next-collision").addEventListener("click", () => nextEvent("Collision"));
  $("next-grab").addEventListener("click", () => nextEvent("Grab"));
  for (const k of ["ir", "fov", "trails"]) $("show-" + k).addEventListener("change", (e) => { S.show[k] = e.target.checked; redraw(); });
  $("fit").addEventListener("click", () => { if (arena) { arena.userMoved = false; arena.fit(); redraw(); } });
  window.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); play(!S.playing); }
    else if (e.key === "ArrowRight") step(1);
    else if (e.key === "ArrowLeft") step(-1);
  });
  window.addEventListener("resize", redraw);

  // The URL fragment: #t=<ms>&r=<robot>.
  function writeHash() {
    const h = "#t=" + Math.round(S.t) + (S.sel >= 0 ? "&r=" + S.sel : "");
    if (location.hash !== h) history.replaceState(null, "", h);
  }
  function readHash() {
    const q = new URLSearchParams(location.hash.replace(/^#/, ""));
    if (q.has("t")) S.t = snap(Number(q.get("t")) || 0);
    if (q.has("r")) { const r = Number(q.get("r")); S.sel = r >= 0 && r < M.robots ? r : -1; }
  }
  readHash();
  window.addEventListener("hashchange", () => { readHash(); panel(); redraw(); });

  // What the selected robot is doing at the current time.
  function describe(r, t) {
    const p = M.pointAt(r, t), lb = lanes.label(r, t);
    const src = p.behavior >= 0 ? sourceLine(M, p.state, p.behavior, p.pc) : null;
    let f = 0; for (let s = 0; s < p.state; s++) f += (M.behaviors[s] || []).length;
    const E = M.robotEvents(r);
    const held = E.holds.filter((h) => h.t0 <= t && t < h.t1).map((h) => ({ device: M.devices[h.dev], by: M.behName(h.b) }));
    const waits = E.waits.filter((w) => w.t0 <= t && t < w.t1).map((w) => ({ device: M.devices[w.dev], by: M.behName(w.b) }));
    const vals = M.varsAt(r, t);
    return { robot: r, state: lb.state, behavior: lb.behavior, pc: p.pc, source: src, held: held, waits: waits,
      vars: M.varNames.map((n, i) => ({ name: n, value: vals[i] })), flat: p.behavior >= 0 ? f + p.behavior : -1 };
  }
  function panel() {
    const el = $("panel");
    if (S.sel < 0) { el.innerHTML = '<p class="hint">Click a robot or a lane moment.</p>'; return; }
    const d = describe(S.sel, S.t);
    const pose = M.poseAt(S.sel, S.t);
    let h = "<h3>robot " + d.robot + " at " + fmtT(S.t) + "</h3><table>";
    h += "<tr><td>state</td><td>" + esc(d.state) + "</td></tr>";
    h += "<tr><td>behavior</td><td>" + esc(d.behavior) + (d.pc >= 0 ? " (pc " + d.pc + ")" : "") + "</td></tr>";
    if (d.source) h += "<tr><td>source</td><td>" + esc(d.source.file) + ":" + d.source.line + "<br><code>" + esc(d.source.text) + "</code></td></tr>";
    if (pose) h += "<tr><td>pose</td><td>(" + pose.x.toFixed(3) + ", " + pose.y.toFixed(3) + ") m, " + (pose.heading * 180 / Math.PI).toFixed(1) + "°, turret " + (pose.turret * 180 / Math.PI).toFixed(1) + "°</td></tr>";
    h += "<tr><td>locks held</td><td>" + (d.held.map((x) => esc(x.device) + " by " + esc(x.by)).join("<br>") || "none") + "</td></tr>";
    h += "<tr><td>waits for</td><td>" + (d.waits.map((x) => esc(x.device) + " (" + esc(x.by) + ")").join("<br>") || "nothing") + "</td></tr>";
    h += "</table><h3>vars</h3><table>" + d.vars.map((v) => "<tr><td>" + esc(v.name) + "</td><td>" + esc(v.value) + "</td></tr>").join("") + "</table>";
    const E = M.robotEvents(S.sel), ev = E.list, i = lastAtOrBefore(E.times, S.t);
    const recent = ev.slice(Math.max(0, i - 9), i + 1).reverse();
    h += "<h3>events up to now</h3><table>" + recent.map((e) => "<tr><td>" + fmtT(e.t) + "</td><td>" + esc(eventText(e)) + "</td></tr>").join("") + "</table>";
    el.innerHTML = h;
  }
  function eventText(e) {
    const b = (i) => M.behName(e.a[i]);
    switch (e.k) {
      case "Preempt": return b(0) + " preempted by " + b(1);
      case "Block": case "Unblock": return e.k + " " + b(0) + " on " + M.devices[e.a[1]];
      case "LockTake": case "LockRelease": return e.k + " " + b(0) + ": " + e.a.slice(1).map((d) => M.devices[d]).join(", ");
      case "OpStart": case "OpEnd": case "OpAbort": case "OpFault": return e.k + " " + M.ops[e.a[1]] + " (" + b(0) + ")";
      case "StateChange": return M.states[e.a[0]] + " → " + M.states[e.a[1]];
      case "Grab": case "Drop": case "Returned": return e.k + " target " + e.a[0];
      case "Collision": return "collision with robot " + e.a[0];
      case "Localized": return e.a[0] ? "localized" : "localization failed";
      case "Death": case "Dropout": return e.k;
      default: return e.k + " " + b(0);
    }
  }

  // The animation loop: advance the clock while playing, draw when something changed.
  const frames = [];
  const cost = { arena: 0, lanes: 0 };
  function render(now) {
    if (!S.dirty) return;
    S.dirty = false;
    const a = performance.now();
    if (arena) arena.draw(S.t, S.sel, S.show);
    const b = performance.now();
    lanes.draw(S.t, S.sel);
    const c = performance.now();
    cost.arena = b - a; cost.lanes = c - b;
    $("clock").textContent = fmtT(S.t) + " / " + fmtT(M.end);
    $("scrub").value = String(Math.round(S.t));
    if (S.playing && Math.floor(now / 250) !== S.lastPanel) { S.lastPanel = Math.floor(now / 250); panel(); writeHash(); }
  }
  function loop(now) {
    if (S.playing) {
      const dt = Math.min(250, now - (S.last || now));
      S.t = Math.min(M.end, S.t + dt * S.speed);
      if (S.t >= M.end) play(false);
      S.dirty = true;
      frames.push(now);
      while (frames.length && frames[0] < now - 2000) frames.shift();
    }
    S.last = now;
    render(now);
    requestAnimationFrame(loop);
  }
  panel(); redraw();
  requestAnimationFrame((now) => {
    loop(now);
    // What tests read: the clock, what was drawn, and the controls a user has.
    window.__replay = {
      robots: () => M.robots,
      time: () => S.t,
      end: () => M.end,
      dt: () => M.dt,
      seek: (ms) => { play(false); seek(ms); render(performance.now()); return S.t; },
      step: (n) => { step(n); render(performance.now()); return S.t; },
      play: (speed) => { if (speed) { S.speed = speed; $("speed").value = String(speed); } play(true); },
      pause: () => play(false),
      select: (r) => select(r),
      selected: () => S.sel,
      drawn: (r) => (arena ? arena.drawn[r] || null : null),
      screen: (r) => (arena && arena.drawn[r] ? arena.toScreen(arena.drawn[r].x, arena.drawn[r].y) : null),
      lane: (r) => lanes.label(r, S.t),
      describe: (r) => describe(r, S.t),
      nextEvent: (kind) => nextEvent(kind),
      fps: () => (frames.length > 1 ? (frames.length - 1) / ((frames[frames.length - 1] - frames[0]) / 1000) : 0),
      decimation: () => data.poses.decimation,
      loadMs: Math.round(performance.now() - t0),
      loadParts: { phases: M.phases, parse: Math.round(tParsed - t0), model: Math.round(tModel - tParsed), navigationToReady: Math.round(performance.now()) },
      cost: () => Object.assign({}, cost),
    };
    window.__replayReady = true;
  });
})();
