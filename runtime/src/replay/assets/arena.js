// arena.js — the arena view on a canvas: walls, obstacles, home, landmarks, targets, robots
// with heading, IR range and camera field of view on demand, trails, scale bar; pan & zoom.
"use strict";

const CSS_COLORS = { red: "#d62728", green: "#2ca02c", blue: "#1f77b4", yellow: "#e6c619",
  orange: "#ff7f0e", purple: "#9467bd", white: "#f4f4f4" };
const STATE_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"];

const TARGET_COLOR = "#ffd400";

function stateColor(s) { return STATE_COLORS[s % STATE_COLORS.length]; }

function Arena(canvas, M, opts) {
  this.c = canvas; this.M = M; this.opts = opts;
  this.sc = M.d.scenario;
  this.view = { cx: 0, cy: 0, scale: 50 };
  this.drawn = [];
  this.fit();
  const self = this;
  let drag = null;
  this.userMoved = false;
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, moved: false }; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 2) { drag.moved = true; self.userMoved = true; }
    self.view.cx -= dx / self.view.scale; self.view.cy += dy / self.view.scale;
    drag.x = e.clientX; drag.y = e.clientY;
    opts.redraw();
  });
  let dragged = false;
  window.addEventListener("mouseup", () => { dragged = !!(drag && drag.moved); drag = null; });
  canvas.addEventListener("click", (e) => { if (!dragged) self.click(e); dragged = false; });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    self.userMoved = true;
    const w = self.toWorld(e.offsetX, e.offsetY);
    const k = Math.exp(-e.deltaY * 0.0015);
    self.view.scale = Math.min(2000, Math.max(2, self.view.scale * k));
    const w2 = self.toWorld(e.offsetX, e.offsetY);
    self.view.cx += w.x - w2.x; self.view.cy += w.y - w2.y;
    opts.redraw();
  }, { passive: false });
}

Arena.prototype.fit = function () {
  const a = this.sc.arena, c = this.c;
  const w = c.clientWidth || 600, h = c.clientHeight || 400;
  this.view.cx = a.origin[0] + a.width / 2;
  this.view.cy = a.origin[1] + a.height / 2;
  this.view.scale = 0.92 * Math.min(w / a.width, h / a.height);
};

Arena.prototype.toScreen = function (x, y) {
  const c = this.c;
  return { x: (x - this.view.cx) * this.view.scale + c.clientWidth / 2,
           y: c.clientHeight / 2 - (y - this.view.cy) * this.view.scale };
};

Arena.prototype.toWorld = function (sx, sy) {
  const c = this.c;
  return { x: (sx - c.clientWidth / 2) / this.view.scale + this.view.cx,
           y: (c.clientHeight / 2 - sy) / this.view.scale + this.view.cy };
};

Arena.prototype.click = function (e) {
  const rect = this.c.getBoundingClientRect();
  const sx = e.clientX - rect.left, sy = e.clientY - rect.top;
  if (sx < 0 || sy < 0 || sx > rect.width || sy > rect.height) return;
  let best = -1, bd = 1e9;
  for (let r = 0; r < this.drawn.length; r++) {
    const p = this.drawn[r];
    if (!p) continue;
    const s = this.toScreen(p.x, p.y);
    const dd = Math.hypot(s.x - sx, s.y - sy);
    if (dd < bd) { bd = dd; best = r; }
  }
  const rr = Math.max(8, (this.sc.robot_radius || 0.1) * this.view.scale * 1.5);
  this.opts.select(bd <= rr ? best : -1);
};

Arena.prototype.draw = function (t, sel, show) {
  const c = this.c, M = this.M, sc = this.sc, v = this.view;
  const dpr = window.devicePixelRatio || 1;
  const W = c.clientWidth, H = c.clientHeight;
  if (c.width !== Math.round(W * dpr) || c.height !== Math.round(H * dpr)) {
    c.width = Math.round(W * dpr); c.height = Math.round(H * dpr);
    // Until the user pans or zooms, the arena keeps fitting the window.
    if (!this.userMoved) this.fit();
  }
  const g = c.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = "#eef0f2"; g.fillRect(0, 0, W, H);
  // World transform: metres, y up.
  g.save();
  g.translate(W / 2, H / 2); g.scale(v.scale, -v.scale); g.translate(-v.cx, -v.cy);
  const px = 1 / v.scale;
  const a = sc.arena;
  g.fillStyle = "#ffffff"; g.fillRect(a.origin[0], a.origin[1], a.width, a.height);
  g.lineWidth = 3 * px; g.strokeStyle = "#333"; g.strokeRect(a.origin[0], a.origin[1], a.width, a.height);
  g.fillStyle = "#888";
  for (const o of a.obstacles || []) g.fillRect(o.min[0], o.min[1], o.max[0] - o.min[0], o.max[1] - o.min[1]);
  // Home.
  g.fillStyle = "rgba(44,160,44,0.12)"; g.strokeStyle = "#2ca02c"; g.lineWidth = 1.5 * px;
  g.beginPath(); g.arc(sc.home.position[0], sc.home.position[1], sc.home.radius, 0, 2 * Math.PI); g.fill(); g.stroke();
  // Landmarks.
  for (const l of sc.landmarks || []) {
    g.fillStyle = CSS_COLORS[l.color] || "#000"; g.strokeStyle = "#000"; g.lineWidth = px;
    const s = Math.max(0.12, 8 * px);
    g.fillRect(l.position[0] - s / 2, l.position[1] - s / 2, s, s); g.strokeRect(l.position[0] - s / 2, l.position[1] - s / 2, s, s);
  }
  // Trails: the last 30 s of each shown robot's path.
  const showTrail = (r) => show.trails && (M.robots <= 50 || r === sel);
  if (show.trails && M.frames > 1) {
    g.lineWidth = 1.2 * px;
    const f1 = Math.max(0, lastAtOrBefore(M.times, t));
    const f0 = Math.max(0, lastAtOrBefore(M.times, t - 30000));
    const stride = Math.max(1, Math.ceil((f1 - f0) / 300));
    for (let r = 0; r < M.robots; r++) {
      if (!showTrail(r)) continue;
      g.strokeStyle = r === sel ? "rgba(214,39,40,0.8)" : "rgba(60,60,60,0.35)";
      g.beginPath();
      for (let f = f0; f <= f1; f += stride) {
        const o = (r * M.frames + f) * 3;
        if (f === f0) g.moveTo(M.pose[o] / 1000, M.pose[o + 1] / 1000); else g.lineTo(M.pose[o] / 1000, M.pose[o + 1] / 1000);
      }
      const p = M.poseAt(r, t);
      if (p) g.lineTo(p.x, p.y);
      g.stroke();
    }
  }
  // Targets: free ones as dots (dim once home), carried ones at their robot's gripper.
  const carried = {};
  for (let i = 0; i < M.targets.length; i++) {
    const tg = M.targets[i];
    const h = tg.hist[Math.max(0, lastAtOrBefore(tg.times, t))];
    if (h.by >= 0) { carried[h.by] = i; continue; }
    g.fillStyle = TARGET_COLOR; g.globalAlpha = h.home ? 0.4 : 1; g.strokeStyle = "#000"; g.lineWidth = px;
    g.beginPath(); g.arc(h.x, h.y, Math.max(0.05, 3 * px), 0, 2 * Math.PI); g.fill(); g.stroke();
    g.globalAlpha = 1;
  }
  // Robots.
  const rad = sc.robot_radius || 0.1;
  const fov = (sc.camera && sc.camera.fov) || 0, view = (sc.camera && sc.camera.max_view_distance) || 0;
  this.drawn = new Array(M.robots);
  // One path per fill color and one per stroke: a thousand robots are a handful of draw
  // calls, which keeps software-rendered frames fast.
  const bodies = {}, ir = new Path2D(), fovs = new Path2D(), heads = new Path2D(), outlines = new Path2D();
  const loads = [];
  for (let r = 0; r < M.robots; r++) {
    const p = M.poseAt(r, t);
    if (!p) continue;
    this.drawn[r] = p;
    const dead = M.deaths[r] !== undefined && M.deaths[r] <= t;
    const color = dead ? "#999" : stateColor(M.pointAt(r, t).state);
    const body = bodies[color] || (bodies[color] = new Path2D());
    body.moveTo(p.x + rad, p.y); body.arc(p.x, p.y, rad, 0, 2 * Math.PI);
    outlines.moveTo(p.x + rad, p.y); outlines.arc(p.x, p.y, rad, 0, 2 * Math.PI);
    heads.moveTo(p.x, p.y); heads.lineTo(p.x + Math.cos(p.heading) * rad, p.y + Math.sin(p.heading) * rad);
    if (show.ir && sc.ir_range) { ir.moveTo(p.x + rad + sc.ir_range, p.y); ir.arc(p.x, p.y, rad + sc.ir_range, 0, 2 * Math.PI); }
    if (show.fov && fov > 0 && view > 0) { fovs.moveTo(p.x, p.y); const aim = p.heading + p.turret; fovs.arc(p.x, p.y, view, aim - fov / 2, aim + fov / 2); fovs.closePath(); }
    if (carried[r] !== undefined) loads.push(p);
  }
  if (show.fov) { g.fillStyle = "rgba(148,103,189,0.12)"; g.fill(fovs); }
  if (show.ir) { g.strokeStyle = "rgba(31,119,180,0.35)"; g.lineWidth = px; g.stroke(ir); }
  for (const color in bodies) { g.fillStyle = color; g.fill(bodies[color]); }
  g.strokeStyle = "#222"; g.lineWidth = px; g.stroke(outlines);
  g.strokeStyle = "#fff"; g.lineWidth = 2 * px; g.stroke(heads);
  if (loads.length) {
    const tg = new Path2D();
    const tr = Math.max(0.04, 2.5 * px);
    for (const p of loads) {
      const x = p.x + Math.cos(p.heading) * rad * 1.3, y = p.y + Math.sin(p.heading) * rad * 1.3;
      tg.moveTo(x + tr, y); tg.arc(x, y, tr, 0, 2 * Math.PI);
    }
    g.fillStyle = TARGET_COLOR; g.fill(tg); g.strokeStyle = "#000"; g.lineWidth = px; g.stroke(tg);
  }
  if (sel >= 0 && this.drawn[sel]) {
    const p = this.drawn[sel];
    g.strokeStyle = "#d62728"; g.lineWidth = 3 * px;
    g.beginPath(); g.arc(p.x, p.y, rad + 1.5 * px, 0, 2 * Math.PI); g.stroke();
  }
  g.restore();
  // Robot numbers when they are large enough to read.
  if (rad * v.scale > 7 && M.robots <= 200) {
    g.fillStyle = "#000"; g.font = "11px sans-serif"; g.textAlign = "center";
    for (let r = 0; r < M.robots; r++) {
      const p = this.drawn[r]; if (!p) continue;
      const s = this.toScreen(p.x, p.y);
      g.fillText(String(r), s.x, s.y - rad * v.scale - 3);
    }
  }
  this.scaleBar(g, W, H);
};

// A bar of a round length (1, 2 or 5 × 10^k m) near 100 px.
Arena.prototype.scaleBar = function (g, W, H) {
  const m = 100 / this.view.scale;
  const p = Math.pow(10, Math.floor(Math.log10(m)));
  const len = [1, 2, 5, 10].map((k) => k * p).filter((x) => x <= m * 1.5).pop() || p;
  const px = len * this.view.scale;
  g.strokeStyle = "#000"; g.lineWidth = 2;
  g.beginPath(); g.moveTo(12, H - 14); g.lineTo(12 + px, H - 14);
  g.moveTo(12, H - 19); g.lineTo(12, H - 9); g.moveTo(12 + px, H - 19); g.lineTo(12 + px, H - 9); g.stroke();
  g.fillStyle = "#000"; g.font = "12px sans-serif"; g.textAlign = "left";
  g.fillText(len >= 1 ? len + " m" : Math.round(len * 100) + " cm", 16 + px, H - 10);
};
