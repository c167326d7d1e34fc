// Drawing math of the page, pure (no DOM): forward kinematics to draw the arm, view transforms,
// obstacle shapes and hit tests, the C-space bitmap's decoding, and sampling a motion in time.
// The server owns IK, collision and planning; nothing here decides whether a pose is free.
// Unit-tested with `node --test tests/js` (tests/js/geom.test.mjs).

/** Elbow and tip of the arm at q = [q1, q2] (radians): x along q1 = 0, counter-clockwise. */
export function fk(arm, q) {
  const [a1, a2] = arm.link_lengths_m;
  const elbow = [a1 * Math.cos(q[0]), a1 * Math.sin(q[0])];
  const t = q[0] + q[1];
  return { elbow, tip: [elbow[0] + a2 * Math.cos(t), elbow[1] + a2 * Math.sin(t)] };
}

/** The two link bodies at q as corner lists (the brick from -overhang to length, full width). */
export function linkCorners(arm, q) {
  const { elbow } = fk(arm, q);
  const origins = [[0, 0], elbow];
  const angles = [q[0], q[0] + q[1]];
  return [0, 1].map((i) => {
    const x0 = -arm.link_overhangs_m[i];
    const x1 = arm.link_lengths_m[i];
    const h = arm.link_widths_m[i] / 2;
    const c = Math.cos(angles[i]);
    const s = Math.sin(angles[i]);
    return [[x0, -h], [x1, -h], [x1, h], [x0, h]].map(([x, y]) => [
      origins[i][0] + c * x - s * y,
      origins[i][1] + s * x + c * y,
    ]);
  });
}

/** Corners of a rectangle of full size [w, h] centred at c, rotated by angleDeg (CCW). */
export function rectCorners(center, size, angleDeg) {
  const a = (angleDeg * Math.PI) / 180;
  const c = Math.cos(a);
  const s = Math.sin(a);
  const [w, h] = [size[0] / 2, size[1] / 2];
  return [[-w, -h], [w, -h], [w, h], [-w, h]].map(([x, y]) => [center[0] + c * x - s * y, center[1] + s * x + c * y]);
}

/** The circle through three points, or null when they are (nearly) collinear. */
export function circleThrough(p1, p2, p3) {
  const [ax, ay] = p1;
  const [bx, by] = p2;
  const [cx, cy] = p3;
  const d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
  const scale = Math.max(Math.hypot(bx - ax, by - ay), Math.hypot(cx - ax, cy - ay), 1e-300);
  if (Math.abs(d) < 1e-9 * scale * scale) return null;
  const a2 = ax * ax + ay * ay;
  const b2 = bx * bx + by * by;
  const c2 = cx * cx + cy * cy;
  const ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d;
  const uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d;
  return { center: [ux, uy], radius: Math.hypot(ax - ux, ay - uy) };
}

/** True when p is inside the polygon (even-odd rule). */
export function pointInPolygon(p, poly) {
  let inside = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i];
    const [xj, yj] = poly[j];
    if (yi > p[1] !== yj > p[1] && p[0] < ((xj - xi) * (p[1] - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

/** Distance from p to the segment a–b. */
export function distToSegment(p, a, b) {
  const dx = b[0] - a[0];
  const dy = b[1] - a[1];
  const l2 = dx * dx + dy * dy;
  const t = l2 === 0 ? 0 : Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2));
  return Math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy));
}

/**
 * The workspace shape of an obstacle as the page edits it: a scene `[[obstacles]]` entry, or
 * the server's outline for kinds the page cannot draw itself (taught circles, images).
 * Returns {circle: {center, radius}} or {polygons: [[...]]} or {jointBox: {min, max}} or null.
 */
export function obstacleShape(spec, outline) {
  switch (spec.kind) {
    case 'circle':
      return { circle: { center: spec.center_m, radius: spec.radius_m } };
    case 'rect':
      return { polygons: [rectCorners(spec.center_m, spec.size_m, spec.angle_deg ?? 0)] };
    case 'polygon':
      return { polygons: [spec.vertices_m] };
    case 'joint-box':
      return { jointBox: { min: spec.min_rad, max: spec.max_rad } };
    default:
      if (!outline) return null;
      if (outline.shape === 'circle') return { circle: { center: outline.center_m, radius: outline.radius_m } };
      if (outline.shape === 'polygons') return { polygons: outline.polygons_m };
      if (outline.shape === 'joint-box') return { jointBox: { min: outline.min_rad, max: outline.max_rad } };
      return null;
  }
}

/** True when workspace point p is on the shape (within tol metres of its boundary or inside). */
export function hitShape(shape, p, tol) {
  if (!shape) return false;
  if (shape.circle) return Math.hypot(p[0] - shape.circle.center[0], p[1] - shape.circle.center[1]) <= shape.circle.radius + tol;
  if (shape.polygons) {
    return shape.polygons.some(
      (poly) => pointInPolygon(p, poly) || poly.some((a, i) => distToSegment(p, a, poly[(i + 1) % poly.length]) <= tol),
    );
  }
  return false;
}

/** The obstacle moved by d = [dx, dy] metres (workspace kinds) as a new spec. */
export function moveObstacle(spec, d) {
  const add = (p) => [p[0] + d[0], p[1] + d[1]];
  switch (spec.kind) {
    case 'circle':
    case 'rect':
      return { ...spec, center_m: add(spec.center_m) };
    case 'polygon':
      return { ...spec, vertices_m: spec.vertices_m.map(add) };
    default:
      return spec;
  }
}

/** A joint box moved by d = [dq1, dq2] radians. */
export function moveJointBox(spec, d) {
  return { ...spec, min_rad: [spec.min_rad[0] + d[0], spec.min_rad[1] + d[1]], max_rad: [spec.max_rad[0] + d[0], spec.max_rad[1] + d[1]] };
}

/**
 * A view mapping a world box [x0, x1] × [y0, y1] onto a canvas of w × h pixels, y up, equal
 * scale on both axes, centred. toPx(p) and toWorld(px) are inverses.
 */
export function makeView(w, h, box, pad = 0) {
  const [x0, x1, y0, y1] = box;
  const scale = Math.min((w - 2 * pad) / (x1 - x0), (h - 2 * pad) / (y1 - y0));
  const ox = w / 2 - (scale * (x0 + x1)) / 2;
  const oy = h / 2 + (scale * (y0 + y1)) / 2;
  return {
    scale,
    toPx: (p) => [ox + scale * p[0], oy - scale * p[1]],
    toWorld: (px) => [(px[0] - ox) / scale, (oy - px[1]) / scale],
  };
}

/** Decodes the server's bit-packed base64 C-space bitmap into one byte per cell (1 = free). */
export function decodeBits(b64, n1, n2) {
  const raw = typeof atob === 'function' ? atob(b64) : Buffer.from(b64, 'base64').toString('binary');
  const out = new Uint8Array(n1 * n2);
  for (let k = 0; k < n1 * n2; k++) out[k] = (raw.charCodeAt(k >> 3) >> (k & 7)) & 1;
  return out;
}

/** The index of the last sample at or before t in a sorted time array (0 before the start). */
export function sampleIndex(t_s, t) {
  let lo = 0;
  let hi = t_s.length - 1;
  if (hi < 0 || t <= t_s[0]) return 0;
  if (t >= t_s[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t_s[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** Linear interpolation of a [q1, q2] series at time t (clamped to the ends). */
export function interpolate(t_s, series, t) {
  const i = sampleIndex(t_s, t);
  if (i >= t_s.length - 1 || t <= t_s[0]) return series[i].slice();
  const f = (t - t_s[i]) / (t_s[i + 1] - t_s[i]);
  return [0, 1].map((j) => series[i][j] + f * (series[i + 1][j] - series[i][j]));
}

/** A joint path sampled at most `step` radians apart (straight in joint space, as planned). */
export function densifyJointPath(waypoints, step) {
  if (waypoints.length === 0) return [];
  const out = [waypoints[0].slice()];
  for (let k = 1; k < waypoints.length; k++) {
    const [a, b] = [waypoints[k - 1], waypoints[k]];
    const n = Math.max(1, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / step));
    for (let i = 1; i <= n; i++) out.push([a[0] + ((b[0] - a[0]) * i) / n, a[1] + ((b[1] - a[1]) * i) / n]);
  }
  return out;
}

/** Round to n decimals for display and for scene values typed by dragging. */
export function round(x, n = 4) {
  const f = 10 ** n;
  return Math.round(x * f) / f;
}
