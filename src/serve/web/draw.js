// Drawing on the page's canvases: the workspace (annulus, obstacles, arm, tip paths), the
// C-space (bitmap, joint boxes, roadmap, path, markers) and the replay plots. Geometry comes
// from geom.js; colours are kept here.

import { fk, linkCorners, densifyJointPath } from './geom.js';

export const COLORS = {
  free: [255, 255, 255],
  blocked: [92, 98, 112],
  annulus: '#eef4fb',
  obstacle: '#8a6d4b',
  obstacleSelected: '#d9822b',
  path: '#1f77b4',
  measured: '#d62728',
  start: '#2b8a3e',
  goal: '#7048e8',
  bad: '#e03131',
  roadmap: 'rgba(31, 119, 180, 0.25)',
  arm: 'rgba(40, 40, 40, 0.85)',
  armGhost: 'rgba(40, 40, 40, 0.18)',
  grid: '#d0d4dc',
};

/** Prepares a canvas for its CSS size at the device's pixel ratio; returns the 2-D context. */
export function setup(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  return { ctx, w, h };
}

function poly(ctx, view, pts) {
  ctx.beginPath();
  pts.forEach((p, i) => {
    const [x, y] = view.toPx(p);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  ctx.closePath();
}

function dot(ctx, [x, y], r, fill, stroke) {
  ctx.beginPath();
  ctx.arc(x, y, r, 0, 2 * Math.PI);
  ctx.fillStyle = fill;
  ctx.fill();
  if (stroke) {
    ctx.strokeStyle = stroke;
    ctx.lineWidth = 2;
    ctx.stroke();
  }
}

export function drawArm(ctx, view, arm, q, style) {
  for (const body of linkCorners(arm, q)) {
    poly(ctx, view, body);
    ctx.fillStyle = style;
    ctx.fill();
  }
  const { elbow, tip } = fk(arm, q);
  dot(ctx, view.toPx([0, 0]), 4, '#fff', '#333');
  dot(ctx, view.toPx(elbow), 3, '#fff', '#333');
  dot(ctx, view.toPx(tip), 2.5, '#333');
}

/** The workspace view. `d` holds everything to draw (see app.js `drawWorkspace`). */
export function drawWorkspace(canvas, d) {
  const { ctx, w, h } = setup(canvas);
  const { view, arm } = d;
  if (!arm) return;
  // reachable annulus
  const c = view.toPx([0, 0]);
  ctx.beginPath();
  ctx.arc(c[0], c[1], arm.reach_m[1] * view.scale, 0, 2 * Math.PI);
  ctx.arc(c[0], c[1], arm.reach_m[0] * view.scale, 0, 2 * Math.PI, true);
  ctx.fillStyle = COLORS.annulus;
  ctx.fill('evenodd');
  ctx.strokeStyle = COLORS.grid;
  ctx.lineWidth = 1;
  ctx.stroke();
  // axes
  ctx.strokeStyle = COLORS.grid;
  ctx.beginPath();
  ctx.moveTo(0, c[1]);
  ctx.lineTo(w, c[1]);
  ctx.moveTo(c[0], 0);
  ctx.lineTo(c[0], h);
  ctx.stroke();
  // obstacles
  d.shapes.forEach((s, i) => {
    if (!s) return;
    const sel = i === d.selected;
    ctx.fillStyle = sel ? COLORS.obstacleSelected : COLORS.obstacle;
    ctx.globalAlpha = 0.85;
    if (s.circle) {
      const p = view.toPx(s.circle.center);
      ctx.beginPath();
      ctx.arc(p[0], p[1], s.circle.radius * view.scale, 0, 2 * Math.PI);
      ctx.fill();
    } else if (s.polygons) {
      for (const pg of s.polygons) {
        poly(ctx, view, pg);
        ctx.fill();
      }
    }
    ctx.globalAlpha = 1;
  });
  // handles of the selected obstacle
  for (const hd of d.handles) dot(ctx, view.toPx(hd.p), 5, '#fff', COLORS.obstacleSelected);
  // tool preview (points clicked so far, a shape being drawn)
  if (d.preview) {
    ctx.strokeStyle = COLORS.obstacleSelected;
    ctx.setLineDash([4, 3]);
    ctx.lineWidth = 1.5;
    if (d.preview.circle) {
      const p = view.toPx(d.preview.circle.center);
      ctx.beginPath();
      ctx.arc(p[0], p[1], d.preview.circle.radius * view.scale, 0, 2 * Math.PI);
      ctx.stroke();
    }
    if (d.preview.polyline && d.preview.polyline.length) {
      ctx.beginPath();
      d.preview.polyline.forEach((p, i) => {
        const [x, y] = view.toPx(p);
        if (i === 0) ctx.moveTo(x, y);
        else ctx.lineTo(x, y);
      });
      if (d.preview.closed) ctx.closePath();
      ctx.stroke();
    }
    ctx.setLineDash([]);
    for (const p of d.preview.points ?? []) dot(ctx, view.toPx(p), 3.5, COLORS.obstacleSelected);
  }
  // the ghost arms at start and goal
  if (d.start) drawArm(ctx, view, arm, d.start, COLORS.armGhost);
  if (d.goal) drawArm(ctx, view, arm, d.goal, COLORS.armGhost);
  // tip paths
  const tipLine = (qs, color, dash) => {
    if (!qs || qs.length < 2) return;
    ctx.strokeStyle = color;
    ctx.lineWidth = 2;
    ctx.setLineDash(dash);
    ctx.beginPath();
    qs.forEach((q, i) => {
      const [x, y] = view.toPx(fk(arm, q).tip);
      if (i === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.setLineDash([]);
  };
  for (const p of d.otherPaths) tipLine(densifyJointPath(p, 0.02), 'rgba(31,119,180,0.35)', []);
  if (d.path) tipLine(densifyJointPath(d.path, 0.01), COLORS.path, []);
  if (d.measured) tipLine(d.measured, COLORS.measured, [5, 4]);
  // the arm at the replay time
  if (d.now) drawArm(ctx, view, arm, d.now, COLORS.arm);
  // start and goal tips, red when not free or not reachable
  for (const m of d.markers) {
    const p = view.toPx(m.xy);
    dot(ctx, p, 7, m.bad ? COLORS.bad : m.color, '#fff');
    ctx.fillStyle = '#222';
    ctx.font = '12px system-ui, sans-serif';
    ctx.fillText(m.label, p[0] + 9, p[1] - 8);
  }
}

const bitmapCache = new WeakMap();

function bitmapCanvas(cs) {
  let c = bitmapCache.get(cs);
  if (c) return c;
  const [n1, n2] = cs.shape;
  c = document.createElement('canvas');
  c.width = n1; // x ↔ q1
  c.height = n2; // y ↔ q2, up
  const ctx = c.getContext('2d');
  const img = ctx.createImageData(n1, n2);
  for (let i = 0; i < n1; i++) {
    for (let j = 0; j < n2; j++) {
      const free = cs.free[i * n2 + j];
      const k = ((n2 - 1 - j) * n1 + i) * 4;
      const col = free ? COLORS.free : COLORS.blocked;
      img.data[k] = col[0];
      img.data[k + 1] = col[1];
      img.data[k + 2] = col[2];
      img.data[k + 3] = 255;
    }
  }
  ctx.putImageData(img, 0, 0);
  bitmapCache.set(cs, c);
  return c;
}

/** The C-space view: q1 along x, q2 along y (up), both in radians. */
export function drawCSpace(canvas, d) {
  const { ctx, w, h } = setup(canvas);
  const { view, cs } = d;
  if (!cs) return;
  const [n1, n2] = cs.shape;
  const half = cs.step_rad / 2;
  const p0 = view.toPx([cs.lo_rad[0] - half, cs.lo_rad[1] + (n2 - 0.5) * cs.step_rad]);
  const p1 = view.toPx([cs.lo_rad[0] + (n1 - 0.5) * cs.step_rad, cs.lo_rad[1] - half]);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(bitmapCanvas(cs), p0[0], p0[1], p1[0] - p0[0], p1[1] - p0[1]);
  // ticks every 90°
  ctx.fillStyle = '#555';
  ctx.font = '11px system-ui, sans-serif';
  for (const deg of [-90, 0, 90]) {
    const r = (deg * Math.PI) / 180;
    const x = view.toPx([r, 0])[0];
    const y = view.toPx([0, r])[1];
    ctx.fillText(`${deg}°`, x - 8, h - 4);
    ctx.fillText(`${deg}°`, 2, y + 4);
  }
  ctx.fillText('q1 →', w - 34, h - 4);
  ctx.fillText('q2 ↑', 4, 12);
  // joint boxes
  d.boxes.forEach((b) => {
    const a = view.toPx(b.min);
    const c = view.toPx(b.max);
    ctx.strokeStyle = b.selected ? COLORS.obstacleSelected : COLORS.obstacle;
    ctx.lineWidth = b.selected ? 2.5 : 1.5;
    ctx.strokeRect(a[0], c[1], c[0] - a[0], a[1] - c[1]);
  });
  if (d.preview) {
    const a = view.toPx(d.preview.min);
    const c = view.toPx(d.preview.max);
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = COLORS.obstacleSelected;
    ctx.strokeRect(a[0], c[1], c[0] - a[0], a[1] - c[1]);
    ctx.setLineDash([]);
  }
  // roadmap
  if (d.roadmap) {
    ctx.strokeStyle = COLORS.roadmap;
    ctx.lineWidth = 0.7;
    ctx.beginPath();
    const nodes = d.roadmap.nodes_rad;
    for (const [a, b] of d.roadmap.edges) {
      const pa = view.toPx(nodes[a]);
      const pb = view.toPx(nodes[b]);
      ctx.moveTo(pa[0], pa[1]);
      ctx.lineTo(pb[0], pb[1]);
    }
    ctx.stroke();
    ctx.fillStyle = 'rgba(31,119,180,0.6)';
    for (const q of nodes) {
      const p = view.toPx(q);
      ctx.fillRect(p[0] - 1, p[1] - 1, 2, 2);
    }
  }
  const line = (qs, color, width, dash) => {
    if (!qs || qs.length < 2) return;
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.setLineDash(dash);
    ctx.beginPath();
    qs.forEach((q, i) => {
      const [x, y] = view.toPx(q);
      if (i === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.setLineDash([]);
  };
  for (const p of d.otherPaths) line(p, 'rgba(31,119,180,0.35)', 1.5, []);
  line(d.path, COLORS.path, 2.5, []);
  line(d.measured, COLORS.measured, 1.5, [4, 3]);
  if (d.now) dot(ctx, view.toPx(d.now), 5, COLORS.arm, '#fff');
  for (const m of d.markers) dot(ctx, view.toPx(m.q), 7, m.bad ? COLORS.bad : m.color, '#fff');
}

/** A time plot: series [{label, color, dash, t, y}] with a cursor at time `now`. */
export function drawPlot(canvas, { title, yLabel, series, now, duration }) {
  const { ctx, w, h } = setup(canvas);
  const L = 52;
  const R = 8;
  const T = 18;
  const B = 20;
  ctx.fillStyle = '#222';
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillText(title, L, 12);
  if (!series.length || !duration) {
    ctx.fillStyle = '#777';
    ctx.fillText('no motion yet: plan a path, then Run', L, h / 2);
    return;
  }
  let lo = Infinity;
  let hi = -Infinity;
  for (const s of series) for (const v of s.y) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (!(hi > lo)) { hi = lo + 1e-3; lo -= 1e-3; }
  const pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  const X = (t) => L + ((w - L - R) * t) / duration;
  const Y = (v) => T + ((h - T - B) * (hi - v)) / (hi - lo);
  ctx.strokeStyle = COLORS.grid;
  ctx.strokeRect(L, T, w - L - R, h - T - B);
  ctx.fillStyle = '#555';
  ctx.font = '10px system-ui, sans-serif';
  ctx.fillText(hi.toPrecision(3), 2, T + 8);
  ctx.fillText(lo.toPrecision(3), 2, h - B);
  ctx.fillText(yLabel, 2, (T + h - B) / 2);
  ctx.fillText('0 s', L, h - 6);
  ctx.fillText(`${duration.toFixed(1)} s`, w - R - 30, h - 6);
  series.forEach((s, k) => {
    ctx.strokeStyle = s.color;
    ctx.lineWidth = 1.5;
    ctx.setLineDash(s.dash ?? []);
    ctx.beginPath();
    s.t.forEach((t, i) => {
      if (i === 0) ctx.moveTo(X(t), Y(s.y[i]));
      else ctx.lineTo(X(t), Y(s.y[i]));
    });
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = s.color;
    ctx.fillText(s.label, L + 8 + k * 110, T + 12);
  });
  ctx.strokeStyle = '#333';
  ctx.beginPath();
  ctx.moveTo(X(now), T);
  ctx.lineTo(X(now), h - B);
  ctx.stroke();
}
