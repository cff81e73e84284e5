// model.js — the run as the views ask for it: pose of a robot at a time, its program point
// (state, behavior, pc), its locks, waits and vars then, targets' whereabouts, events by kind.
"use strict";

function buildModel(d) {
  const M = { d: d, robots: d.robots, dt: d.dt_ms, end: d.end_ms };
  const T = [performance.now()];
  M.states = d.states || [];
  M.behaviors = d.behaviors || [];
  M.devices = d.devices || [];
  M.ops = d.ops || [];
  M.varNames = d.vars || [];
  // Flat behavior index <-> (state, index in state), as the encoder numbers them.
  M.flat = [];
  M.behaviors.forEach((bs, s) => bs.forEach((name, i) => M.flat.push({ s: s, i: i, name: name })));
  M.behName = (f) => (M.flat[f] ? M.flat[f].name : "?");

  // Poses: absolute mm/mrad per robot and frame.
  const P = d.poses || { frames: 0 };
  M.frames = P.frames || 0;
  M.times = new Float64Array(M.frames);
  const tv = decodeStream(P.times);
  let acc = 0;
  for (let f = 0; f < M.frames; f++) { acc += tv[f] || 0; M.times[f] = acc; }
  M.pose = new Int32Array(M.frames * M.robots * 3);
  const pv = decodeStream(P.data);
  for (let r = 0, k = 0; r < M.robots; r++) {
    let x = 0, y = 0, h = 0;
    for (let f = 0; f < M.frames; f++, k += 3) {
      x += unzig(pv[k]); y += unzig(pv[k + 1]); h += unzig(pv[k + 2]);
      const o = (r * M.frames + f) * 3;
      M.pose[o] = x; M.pose[o + 1] = y; M.pose[o + 2] = h;
    }
  }
  // The turret (relative to the heading), mrad per robot and frame, from its changes.
  M.turret = new Int32Array(M.frames * M.robots);
  (P.turret || []).forEach((s, r) => {
    const tv = decodeStream(s);
    let f = 0, a = 0;
    for (let k = 0; k + 1 < tv.length; k += 2) {
      const f2 = f + tv[k];
      M.turret.fill(a, r * M.frames + f, r * M.frames + Math.min(f2, M.frames));
      f = f2; a += unzig(tv[k + 1]);
    }
    if (f < M.frames) M.turret.fill(a, r * M.frames + f, (r + 1) * M.frames);
  });
  T.push(performance.now());
  M.poseEveryMs = M.frames > 1 ? (M.times[M.frames - 1] - M.times[0]) / (M.frames - 1) : M.dt;

  // Program points, per robot (every frame colors every robot by its state).
  const counts = d.counts || [];
  const pts = decodeStream(d.points);
  const kinds = d.kinds || [];
  M.points = [];
  let pi = 0;
  for (let r = 0; r < M.robots; r++) {
    const n0 = (counts[r] || [0])[0];
    const p = { t: new Float64Array(n0), s: new Int32Array(n0), b: new Int32Array(n0), pc: new Int32Array(n0) };
    let t = 0;
    for (let j = 0; j < n0; j++, pi += 4) {
      t += pts[pi];
      p.t[j] = t; p.s[j] = pts[pi + 1]; p.b[j] = pts[pi + 2] - 1; p.pc[j] = pts[pi + 3] - 1;
    }
    M.points.push(p);
  }
  T.push(performance.now());
  // The team's marks (what one jumps to, what moves targets), in time order.
  M.byKind = {};
  const mk = decodeStream(d.marks);
  for (let i = 0, t = 0; i < mk.length;) {
    t += mk[i];
    const n = mk[i + 3];
    const a = new Array(n);
    for (let q = 0; q < n; q++) a[q] = mk[i + 4 + q];
    const e = { t: t, r: mk[i + 1], k: kinds[mk[i + 2]], a: a };
    (M.byKind[e.k] = M.byKind[e.k] || []).push(e);
    i += 4 + n;
  }
  // A robot's events, lock holds and waits: decoded when its lane or panel first needs them.
  const cache = new Map();
  M.robotEvents = (r) => {
    let c = cache.get(r);
    if (!c) { c = decodeRobot(M, r, (d.events || [])[r], kinds); cache.set(r, c); }
    return c;
  };
  T.push(performance.now());
  // Vars: per robot, the changes in time order.
  M.vars = (d.var_changes || []).map((l) => l.slice().sort((a, b) => a[0] - b[0]));

  M.poseAt = (r, t) => poseAtImpl(M, r, t);
  M.pointAt = (r, t) => pointAtImpl(M, r, t);
  M.varsAt = (r, t) => varsAtImpl(M, r, t);

  // Targets: where each is (free at a point, carried by a robot, home).
  M.targets = (d.targets || []).map((p) => ({ hist: [{ t: 0, x: p[0], y: p[1], by: -1, home: false }] }));
  const tev = [];
  for (const k of ["Grab", "Drop", "Returned"]) for (const e of M.byKind[k] || []) tev.push(e);
  tev.sort((a, b) => a.t - b.t || (a.k === "Returned") - (b.k === "Returned"));
  for (const e of tev) {
    const tg = M.targets[e.a[0]];
    if (!tg) continue;
    const last = tg.hist[tg.hist.length - 1];
    if (e.k === "Grab") tg.hist.push({ t: e.t, x: last.x, y: last.y, by: e.r, home: false });
    else if (e.k === "Drop") {
      const q = M.poseAt(e.r, e.t);
      tg.hist.push({ t: e.t, x: q.x, y: q.y, by: -1, home: false });
    } else last.home = true;
  }
  M.targets.forEach((tg) => { tg.times = tg.hist.map((h) => h.t); });

  T.push(performance.now());
  M.phases = T.map((x, i) => (i ? Math.round(x - T[i - 1]) : 0));
  M.deaths = {};
  M.byKind.DeadlineMiss = M.byKind.DeadlineMiss || [];
  for (const e of M.byKind.Death || []) M.deaths[e.r] = e.t;
  return M;
}

function decodeRobot(M, r, text, kinds) {
  const evs = decodeStream(text);
  const list = [], times = [];
  for (let i = 0, t = 0; i < evs.length;) {
    t += evs[i];
    const n = evs[i + 2];
    const a = new Array(n);
    for (let q = 0; q < n; q++) a[q] = evs[i + 3 + q];
    list.push({ t: t, k: kinds[evs[i + 1]], a: a, r: r });
    times.push(t);
    i += 3 + n;
  }
  const holds = [], waits = [], openH = {}, openW = {};
  const closeAll = (t) => {
    // A state change stops every behavior (D-19) and so ends their holds and waits.
    for (const k in openH) { openH[k].t1 = t; holds.push(openH[k]); delete openH[k]; }
    for (const k in openW) { openW[k].t1 = t; waits.push(openW[k]); delete openW[k]; }
  };
  for (const e of list) {
    if (e.k === "LockTake") for (const dv of e.a.slice(1)) openH[dv] = { dev: dv, b: e.a[0], t0: e.t, t1: Infinity };
    else if (e.k === "LockRelease") for (const dv of e.a.slice(1)) { if (openH[dv]) { openH[dv].t1 = e.t; holds.push(openH[dv]); delete openH[dv]; } }
    else if (e.k === "Block") openW[e.a[0]] = { dev: e.a[1], b: e.a[0], t0: e.t, t1: Infinity };
    else if (e.k === "Unblock") { if (openW[e.a[0]]) { openW[e.a[0]].t1 = e.t; waits.push(openW[e.a[0]]); delete openW[e.a[0]]; } }
    else if (e.k === "StateChange" || e.k === "Death") closeAll(e.t);
  }
  for (const k in openH) holds.push(openH[k]);
  for (const k in openW) waits.push(openW[k]);
  holds.sort((a, b) => a.t0 - b.t0); waits.sort((a, b) => a.t0 - b.t0);
  return { list: list, times: times, holds: holds, waits: waits };
}

// Robot r's pose at t (m, rad): the sampled pose, linear between samples (heading the short
// way round); exactly the trace's at a sample time.
function poseAtImpl(M, r, t) {
  if (M.frames === 0) return null;
  let f = lastAtOrBefore(M.times, t);
  if (f < 0) f = 0;
  const o = (r * M.frames + f) * 3;
  let x = M.pose[o], y = M.pose[o + 1], h = M.pose[o + 2];
  if (f + 1 < M.frames && t > M.times[f]) {
    const u = (t - M.times[f]) / (M.times[f + 1] - M.times[f]);
    const x2 = M.pose[o + 3], y2 = M.pose[o + 4];
    let dh = M.pose[o + 5] - h;
    while (dh > 3142) dh -= 6283.185;
    while (dh < -3142) dh += 6283.185;
    x += (x2 - x) * u; y += (y2 - y) * u; h += dh * u;
  }
  return { x: x / 1000, y: y / 1000, heading: h / 1000, turret: M.turret[r * M.frames + f] / 1000 };
}

// Robot r's program point after the tick at t: state, behavior holding it, pc.
function pointAtImpl(M, r, t) {
  const p = M.points[r];
  const i = lastAtOrBefore(p.t, t);
  if (i < 0) return { state: 0, behavior: -1, pc: -1, since: 0 };
  return { state: p.s[i], behavior: p.b[i], pc: p.pc[i], since: p.t[i] };
}

function varsAtImpl(M, r, t) {
  const out = M.varNames.map(() => "");
  for (const c of M.vars[r] || []) {
    if (c[0] > t) break;
    out[c[1]] = c[2];
  }
  return out;
}

function sourceLine(M, state, beh, pc) {
  const src = M.d.source;
  if (!src || pc < 0) return null;
  const b = (src.behaviors[state] || [])[beh];
  if (!b) return null;
  const line = b.lines[pc];
  const file = src.files[b.file];
  if (!file || !line) return null;
  if (!file.lineCache) file.lineCache = file.text.split("\n");
  return { file: file.name, line: line, text: (file.lineCache[line - 1] || "").trim() };
}
