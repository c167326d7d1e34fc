// node --test tests/js: the page's pure modules against closed forms.
import test from 'node:test';
import assert from 'node:assert/strict';
import * as G from '../../src/serve/web/geom.js';

const lab = { link_lengths_m: [0.45, 0.3], link_widths_m: [0.05, 0.05], link_overhangs_m: [0.06, 0.05] };
const close = (a, b, eps = 1e-12) => assert.ok(Math.abs(a - b) <= eps, `${a} vs ${b}`);

test('fk: stretched, folded and rotated arms', () => {
  const s = G.fk(lab, [0, 0]);
  close(s.tip[0], 0.75);
  close(s.tip[1], 0);
  const up = G.fk(lab, [Math.PI / 2, 0]);
  close(up.tip[0], 0, 1e-15);
  close(up.tip[1], 0.75);
  const fold = G.fk(lab, [0, Math.PI]);
  close(fold.tip[0], 0.15);
  // the law of cosines: |tip| for any q2
  for (const q of [[0.3, -1.2], [-2.0, 2.5], [1.0, 0.4]]) {
    const t = G.fk(lab, q).tip;
    close(Math.hypot(...t), Math.sqrt(0.45 ** 2 + 0.3 ** 2 + 2 * 0.45 * 0.3 * Math.cos(q[1])), 1e-12);
    const e = G.fk(lab, q).elbow;
    close(Math.hypot(...e), 0.45);
  }
});

test('link corners span -overhang..length and the width', () => {
  const [b1, b2] = G.linkCorners(lab, [0, 0]);
  assert.deepEqual(b1.map((p) => p.map((v) => G.round(v, 9))), [[-0.06, -0.025], [0.45, -0.025], [0.45, 0.025], [-0.06, 0.025]]);
  close(b2[1][0], 0.75);
  close(b2[0][0], 0.4);
  const [r1] = G.linkCorners(lab, [Math.PI / 2, 0]);
  close(r1[1][1], 0.45);
  close(r1[1][0], 0.025, 1e-15);
});

test('rectangle corners rotate about the centre', () => {
  const c = G.rectCorners([1, 2], [2, 1], 90);
  const want = [[1.5, 1], [1.5, 3], [0.5, 3], [0.5, 1]];
  c.forEach((p, i) => { close(p[0], want[i][0], 1e-12); close(p[1], want[i][1], 1e-12); });
});

test('circle through three points; collinear points have none', () => {
  const r = 0.05;
  const c = [0.534, 0.168];
  const pts = [0.3, 1.9, 4.0].map((a) => [c[0] + r * Math.cos(a), c[1] + r * Math.sin(a)]);
  const got = G.circleThrough(...pts);
  close(got.center[0], c[0], 1e-12);
  close(got.center[1], c[1], 1e-12);
  close(got.radius, r, 1e-12);
  assert.equal(G.circleThrough([0, 0], [1, 1], [2, 2]), null);
});

test('hit tests: inside, on the rim within the tolerance, outside', () => {
  const sq = [[0, 0], [1, 0], [1, 1], [0, 1]];
  assert.ok(G.pointInPolygon([0.5, 0.5], sq));
  assert.ok(!G.pointInPolygon([1.5, 0.5], sq));
  const concave = [[0, 0], [2, 0], [2, 2], [1, 2], [1, 1], [0, 1]];
  assert.ok(!G.pointInPolygon([0.5, 1.5], concave));
  assert.ok(G.pointInPolygon([1.5, 1.5], concave));
  close(G.distToSegment([0.5, 1], [0, 0], [1, 0]), 1);
  close(G.distToSegment([2, 0], [0, 0], [1, 0]), 1);
  const circle = G.obstacleShape({ kind: 'circle', center_m: [0, 0], radius_m: 1 });
  assert.ok(G.hitShape(circle, [1.05, 0], 0.1));
  assert.ok(!G.hitShape(circle, [1.2, 0], 0.1));
  const rect = G.obstacleShape({ kind: 'rect', center_m: [0, 0], size_m: [2, 1], angle_deg: 90 });
  assert.ok(G.hitShape(rect, [0, 0.9], 0));
  assert.ok(!G.hitShape(rect, [0.9, 0], 0));
  const taught = G.obstacleShape({ kind: 'taught-circle', joints_rad: [] }, { shape: 'circle', center_m: [1, 1], radius_m: 0.1 });
  assert.deepEqual(taught, { circle: { center: [1, 1], radius: 0.1 } });
  assert.equal(G.obstacleShape({ kind: 'image' }, undefined), null);
});

test('moving obstacles keeps their shape', () => {
  const p = G.moveObstacle({ kind: 'polygon', vertices_m: [[0, 0], [1, 0], [0, 1]] }, [0.5, -1]);
  assert.deepEqual(p.vertices_m, [[0.5, -1], [1.5, -1], [0.5, 0]]);
  const b = G.moveJointBox({ kind: 'joint-box', min_rad: [0, 0], max_rad: [1, 1] }, [0.5, 0.25]);
  assert.deepEqual([b.min_rad, b.max_rad], [[0.5, 0.25], [1.5, 1.25]]);
});

test('views map world to pixels and back, y up, equal scale', () => {
  const v = G.makeView(400, 200, [-1, 1, -1, 1]);
  assert.equal(v.scale, 100);
  assert.deepEqual(v.toPx([0, 0]), [200, 100]);
  assert.deepEqual(v.toPx([1, 1]), [300, 0]);
  const w = v.toWorld(v.toPx([0.3, -0.7]));
  close(w[0], 0.3, 1e-12);
  close(w[1], -0.7, 1e-12);
});

test('the bitmap decodes bit k of byte k/8, least significant first', () => {
  // 3 × 3 cells: free cells 0, 4, 8 (the diagonal) → bits 0b00010001 and 0b00000001
  const b64 = Buffer.from([0b00010001, 0b00000001]).toString('base64');
  assert.deepEqual([...G.decodeBits(b64, 3, 3)], [1, 0, 0, 0, 1, 0, 0, 0, 1]);
});

test('motion sampling: index search and linear interpolation, clamped', () => {
  const t = [0, 1, 2, 4];
  const q = [[0, 0], [1, -1], [2, -2], [4, -4]];
  assert.equal(G.sampleIndex(t, -1), 0);
  assert.equal(G.sampleIndex(t, 1.5), 1);
  assert.equal(G.sampleIndex(t, 9), 3);
  assert.deepEqual(G.interpolate(t, q, 3), [3, -3]);
  assert.deepEqual(G.interpolate(t, q, 10), [4, -4]);
  assert.deepEqual(G.interpolate(t, q, -1), [0, 0]);
});

test('a densified joint path keeps its waypoints and its steps short', () => {
  const w = [[0, 0], [1, 0], [1, 0.5]];
  const d = G.densifyJointPath(w, 0.1);
  assert.deepEqual(d[0], [0, 0]);
  assert.deepEqual(d.at(-1), [1, 0.5]);
  assert.ok(d.some((p) => p[0] === 1 && p[1] === 0));
  for (let i = 1; i < d.length; i++) assert.ok(Math.hypot(d[i][0] - d[i - 1][0], d[i][1] - d[i - 1][1]) <= 0.1 + 1e-12);
});
