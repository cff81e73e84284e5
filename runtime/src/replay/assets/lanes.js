// lanes.js — one timeline lane per robot (in the manner of Groot2's log replay): its state,
// the behavior holding it, lock holds and waits per device, and marks for preemptions,
// deadline misses, priority-inversion blocking, collisions, grabs and drops.
"use strict";

const BEH_COLORS = ["#4e79a7", "#f28e2b", "#59a14f", "#b07aa1", "#76b7b2", "#edc948", "#ff9da7", "#9c755f", "#bab0ac", "#86bcb6"];
const DEV_COLORS = ["#6a3d9a", "#1f78b4", "#33a02c", "#b15928", "#a6cee3", "#fb9a99"];
const ROW = 40, GUTTER = 130;

function Lanes(canvas, M, opts) {
  this.c = canvas; this.M = M; this.opts = opts;
  this.top = 0;            // first robot row shown
  this.window = Math.min(Math.max(M.end, M.dt * 10), 60000);
  const self = this;
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    if (e.ctrlKey || e.shiftKey) {
      self.window = Math.min(Math.max(M.dt * 10, self.window * Math.exp(e.deltaY * 0.002)), Math.max(M.end, M.dt * 10) * 1.05);
    } else {
      const rows = Math.max(1, Math.floor(canvas.clientHeight / ROW));
      self.top = Math.max(0, Math.min(M.robots - rows, self.top + Math.sign(e.deltaY) * Math.max(1, Math.floor(rows / 3))));
    }
    opts.redraw();
  }, { passive: false });
  canvas.addEventListener("click", (e) => {
    const r = self.top + Math.floor(e.offsetY / ROW);
    if (r >= M.robots) return;
    if (e.offsetX > GUTTER) opts.seek(self.timeAtX(e.offsetX));
    opts.select(r);
  });
}

Lanes.prototype.range = function (t) {
  const w = this.window;
  return { t0: t - w / 2, t1: t + w / 2 };
};

Lanes.prototype.timeAtX = function (x) {
  const W = this.c.clientWidth - GUTTER, rg = this.range(this.opts.time());
  return rg.t0 + (x - GUTTER) / W * (rg.t1 - rg.t0);
};

// What the lane shows of robot r at t: its state and the behavior holding it.
Lanes.prototype.label = function (r, t) {
  const M = this.M, p = M.pointAt(r, t);
  const state = M.states[p.state] || "?";
  const beh = p.behavior >= 0 ? ((M.behaviors[p.state] || [])[p.behavior] || "?") : "idle";
  return { state: state, behavior: beh, label: state + " / " + beh };
};

Lanes.prototype.scrollTo = function (r) {
  const rows = Math.max(1, Math.floor(this.c.clientHeight / ROW));
  if (r < this.top || r >= this.top + rows) this.top = Math.max(0, Math.min(this.M.robots - rows, r - Math.floor(rows / 2)));
};

Lanes.prototype.draw = function (t, sel) {
  const c = this.c, M = this.M;
  const dpr = window.devicePixelRatio || 1;
  const W = c.clientWidth, H = c.clientHeight;
  if (c.width !== Math.round(W * dpr) || c.height !== Math.round(H * dpr)) {
    c.width = Math.round(W * dpr); c.height = Math.round(H * dpr);
  }
  const g = c.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
  const rg = this.range(t), span = rg.t1 - rg.t0, LW = W - GUTTER;
  const X = (tt) => GUTTER + (tt - rg.t0) / span * LW;
  const rows = Math.ceil(H / ROW);
  g.font = "11px sans-serif"; g.textBaseline = "middle";
  for (let k = 0; k < rows; k++) {
    const r = this.top + k;
    if (r >= M.robots) break;
    const y = k * ROW;
    if (r === sel) { g.fillStyle = "#fff3f3"; g.fillRect(0, y, W, ROW); }
    g.fillStyle = "#f7f7f7"; g.fillRect(GUTTER, y + 2, LW, ROW - 4);
    // Program points: state band (top), behavior band with names.
    const p = M.points[r];
    let i = Math.max(0, lastAtOrBefore(p.t, rg.t0));
    while (i < p.t.length && p.t[i] <= rg.t1) {
      let j = i + 1;
      while (j < p.t.length && p.s[j] === p.s[i] && p.b[j] === p.b[i]) j++;
      const a = Math.max(GUTTER, X(p.t[i])), b = Math.min(W, j < p.t.length ? X(p.t[j]) : X(M.end + M.dt));
      if (b > a) {
        g.fillStyle = stateColor(p.s[i]); g.fillRect(a, y + 3, b - a, 6);
        if (p.b[i] >= 0) {
          let f = 0; for (let s = 0; s < p.s[i]; s++) f += (M.behaviors[s] || []).length;
          g.fillStyle = BEH_COLORS[(f + p.b[i]) % BEH_COLORS.length]; g.fillRect(a, y + 10, b - a, 15);
          const name = (M.behaviors[p.s[i]] || [])[p.b[i]] || "";
          if (b - a > 30) { g.fillStyle = "#fff"; g.save(); g.beginPath(); g.rect(a, y + 10, b - a, 15); g.clip(); g.fillText(name, a + 3, y + 18); g.restore(); }
        }
      }
      i = j;
    }
    // Locks: holds per device as thin bars, waits in red.
    const nd = Math.max(1, M.devices.length), lh = Math.max(2, Math.floor(10 / nd));
    const E = M.robotEvents(r);
    for (const h of E.holds) {
      if (h.t1 < rg.t0 || h.t0 > rg.t1) continue;
      g.fillStyle = DEV_COLORS[h.dev % DEV_COLORS.length];
      const a = Math.max(GUTTER, X(h.t0)), b = Math.min(W, X(Math.min(h.t1, M.end + M.dt)));
      g.fillRect(a, y + 27 + (h.dev % nd) * lh, Math.max(1, b - a), lh - 1);
    }
    for (const w of E.waits) {
      if (w.t1 < rg.t0 || w.t0 > rg.t1) continue;
      const a = Math.max(GUTTER, X(w.t0)), b = Math.min(W, X(Math.min(w.t1, M.end + M.dt)));
      g.fillStyle = "rgba(214,39,40,0.55)"; g.fillRect(a, y + 10, Math.max(2, b - a), 26);
    }
    // Event marks.
    const et = E.times, ev = E.list;
    for (let e = Math.max(0, lastAtOrBefore(et, rg.t0)); e < ev.length && ev[e].t <= rg.t1; e++) {
      const x = X(ev[e].t), k2 = ev[e].k;
      if (x < GUTTER) continue;
      if (k2 === "Preempt") { g.fillStyle = "#000"; g.beginPath(); g.moveTo(x - 4, y + 10); g.lineTo(x + 4, y + 10); g.lineTo(x, y + 16); g.fill(); }
      else if (k2 === "DeadlineMiss") { g.fillStyle = "#d62728"; g.beginPath(); g.moveTo(x, y + 1); g.lineTo(x + 6, y + 18); g.lineTo(x, y + 36); g.lineTo(x - 6, y + 18); g.fill(); }
      else if (k2 === "Inversion") { g.fillStyle = "#d62728"; g.fillRect(x, y + 2, Math.max(2, M.dt / span * LW), 8); }
      else if (k2 === "Collision") { g.strokeStyle = "#000"; g.lineWidth = 1.5; g.beginPath(); g.moveTo(x - 4, y + 29); g.lineTo(x + 4, y + 37); g.moveTo(x + 4, y + 29); g.lineTo(x - 4, y + 37); g.stroke(); }
      else if (k2 === "Grab" || k2 === "Drop" || k2 === "Returned") { g.fillStyle = k2 === "Grab" ? TARGET_COLOR : "#2ca02c"; g.beginPath(); g.arc(x, y + 33, 3.5, 0, 2 * Math.PI); g.fill(); }
      else if (k2 === "Death" || k2 === "Deadlock") { g.fillStyle = "#000"; g.fillRect(x - 1, y + 2, 3, ROW - 4); }
    }
    // Gutter: robot and what it runs now.
    const lb = this.label(r, t);
    g.fillStyle = "#fff"; g.fillRect(0, y, GUTTER - 2, ROW);
    g.fillStyle = r === sel ? "#d62728" : "#000";
    g.fillText("robot " + r, 4, y + 11);
    g.fillStyle = "#444"; g.fillText(lb.state, 4, y + 24);
    g.fillText(lb.behavior, 4, y + 35);
    g.strokeStyle = "#e0e0e0"; g.beginPath(); g.moveTo(0, y + ROW - 0.5); g.lineTo(W, y + ROW - 0.5); g.stroke();
  }
  // Cursor and time ticks.
  g.strokeStyle = "#d62728"; g.lineWidth = 1.5;
  g.beginPath(); g.moveTo(X(t), 0); g.lineTo(X(t), H); g.stroke();
};
