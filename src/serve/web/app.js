// The page of `plan serve`: state, pointer tools and panels. Every plan, IK and collision
// answer comes from the server over the session (session.js); this file edits the scene (its
// obstacles, queries and settings), sends it as a JSON merge patch over the scene's TOML, and
// draws the newest answer (draw.js, geom.js). `window.__twolink` exposes the state read-only
// for the browser tests and the benchmark.

import * as G from './geom.js';
import { drawWorkspace, drawCSpace, drawPlot, COLORS } from './draw.js';
import { Session } from './session.js';

const $ = (id) => document.getElementById(id);
const HANDLE_PX = 10;

const S = {
  base: null, // TOML of a loaded scene; null = the served scene
  name: '',
  scene: null, // the scene's tables as edited
  dirty: {}, // settings changed: { table: { field: value } }
  answer: null, // the newest plan answer shown
  failed: null, // { error, at } of the newest answer when it failed
  cs: null, // decoded C-space bitmap
  picks: new Map(), // request id -> pick sent
  unresolvedPick: null, // the newest pick sent, until an answer to it is shown
  selected: null,
  activeQuery: 0,
  tool: 'select',
  drag: null,
  points: [], // clicks of the polygon / taught circle tools
  preview: null,
  csPreview: null,
  t: 0,
  playing: false,
  lastRequest: 0,
  pendingDragEnd: null,
  metrics: { rtt: [], server: [], dragToDraw: [] },
  errors: [],
};
window.__twolink = S;

const wsCanvas = $('workspace');
const csCanvas = $('cspace');

function arm() {
  return S.answer?.arm ?? null;
}

function wsView() {
  const a = arm();
  const r = a ? a.reach_m[1] * 1.08 : 1;
  return G.makeView(wsCanvas.clientWidth, wsCanvas.clientHeight, [-r, r, -r, r], 6);
}

function csView() {
  const a = arm();
  const lim = a ? a.joint_limits_rad : [[-Math.PI, Math.PI], [-Math.PI, Math.PI]];
  const pad = 0.03;
  return G.makeView(csCanvas.clientWidth, csCanvas.clientHeight, [lim[0][0] - pad, lim[0][1] + pad, lim[1][0] - pad, lim[1][1] + pad], 4);
}

function queries() {
  return S.scene?.queries ?? [];
}

function query() {
  return queries()[S.activeQuery];
}

// ---- requests ---------------------------------------------------------------------------

function patch() {
  const p = { obstacles: S.scene.obstacles ?? [], queries: queries() };
  for (const [table, fields] of Object.entries(S.dirty)) p[table] = { ...fields };
  return p;
}

function withBase(payload) {
  if (S.base !== null) payload.base = S.base;
  return payload;
}

function replan(opts = {}) {
  if (!S.scene || !S.session) return 0;
  const payload = withBase({
    patch: patch(),
    roadmap: $('show-roadmap').checked,
    simulate: !!opts.simulate,
  });
  if (S.cs && !opts.fullCspace) payload.have_cspace = S.cs.fingerprint;
  // a pick whose answer has not come back yet is part of the scene: send it again, or this
  // request would plan from the configuration before it
  const pick = opts.pick ?? S.unresolvedPick;
  if (pick) payload.pick = pick;
  if (opts.pick) S.unresolvedPick = opts.pick;
  const id = S.session.plan(payload);
  if (pick) S.picks.set(id, pick);
  S.lastRequest = id;
  if (opts.simulate) setStatus('running on the plant…', '');
  return id;
}

function onPlan(msg, rtt) {
  S.metrics.rtt.push(rtt);
  if (msg.server_ms !== undefined) S.metrics.server.push(msg.server_ms);
  const pick = S.picks.get(msg.id);
  for (const k of S.picks.keys()) if (k <= msg.id) S.picks.delete(k);
  if (!msg.ok) {
    S.failed = { error: msg.error, at: msg.at, pick };
    render();
    markDrawn(msg.id);
    return;
  }
  S.failed = null;
  if (msg.cspace) {
    const c = msg.cspace;
    S.cs = { ...c, free: G.decodeBits(c.free_b64, c.shape[0], c.shape[1]) };
  } else if (!S.cs || S.cs.fingerprint !== msg.summary.cspace.fingerprint) {
    // an answer computed against a bitmap we no longer have: ask again with the full bitmap
    replan({ fullCspace: true });
  }
  if (pick && pick === S.unresolvedPick) S.unresolvedPick = null;
  if (pick && msg.picked_rad) {
    const q = queries()[pick.query];
    if (q) {
      if (pick.end === 'start') q.start_rad = msg.picked_rad;
      else setGoal(q, msg.picked_rad);
    }
  }
  const prevMotion = S.answer?.motions?.[S.activeQuery];
  S.answer = msg;
  const m = motion();
  if (!m || !prevMotion || m.t_s.at(-1) !== prevMotion.t_s.at(-1)) S.t = Math.min(S.t, m ? m.t_s.at(-1) : 0);
  render();
  markDrawn(msg.id);
}

function markDrawn(id) {
  const p = S.pendingDragEnd;
  if (p && id >= p.id) {
    S.pendingDragEnd = null;
    requestAnimationFrame(() => S.metrics.dragToDraw.push(performance.now() - p.t0));
  }
}

function setGoal(q, g) {
  delete q.goal_xy_m;
  delete q.elbow;
  delete q.waypoints_rad;
  q.goal_rad = g;
}

// ---- derived drawing state --------------------------------------------------------------

function motion() {
  return S.answer?.motions?.[S.activeQuery] ?? null;
}

function qSummary(k = S.activeQuery) {
  return S.answer?.summary?.queries?.[k] ?? null;
}

function startQ() {
  return query()?.start_rad ?? null;
}

function goalQ() {
  const q = query();
  if (!q) return null;
  if (q.goal_rad) return q.goal_rad;
  const s = qSummary();
  if (s?.goal_rad) return s.goal_rad;
  if (q.waypoints_rad?.length) return q.waypoints_rad.at(-1);
  return null;
}

function shapes() {
  const outlines = S.answer?.outlines ?? [];
  return (S.scene?.obstacles ?? []).map((o, i) => G.obstacleShape(o, outlines[i]));
}

function handles() {
  const o = S.scene?.obstacles?.[S.selected];
  if (!o) return [];
  switch (o.kind) {
    case 'circle':
      return [{ kind: 'radius', p: [o.center_m[0] + o.radius_m, o.center_m[1]] }];
    case 'rect': {
      const c = G.rectCorners(o.center_m, o.size_m, o.angle_deg ?? 0);
      const a = ((o.angle_deg ?? 0) * Math.PI) / 180;
      const r = o.size_m[1] / 2 + 0.04;
      return [
        { kind: 'size', p: c[2] },
        { kind: 'rotate', p: [o.center_m[0] - Math.sin(a) * r, o.center_m[1] + Math.cos(a) * r] },
      ];
    }
    case 'polygon':
      return o.vertices_m.map((p, i) => ({ kind: 'vertex', i, p }));
    default:
      return [];
  }
}

function pathOk() {
  const s = qSummary();
  return !S.failed && s?.found ? s.waypoints_rad : null;
}

function nowQ() {
  const m = motion();
  if (!m || S.failed || !qSummary()?.found) return null;
  return G.interpolate(m.t_s, m.simulated ? m.measured_rad : m.reference_rad, S.t);
}

function markers() {
  const a = arm();
  const out = [];
  if (!a || !query()) return out;
  const check = S.answer?.checks?.[S.activeQuery];
  const fp = S.failed?.pick;
  for (const end of ['start', 'goal']) {
    let q = end === 'start' ? startQ() : goalQ();
    let xy = q ? G.fk(a, q).tip : null;
    let bad = end === 'start' ? check?.start?.free === false : check?.goal?.free === false;
    if (S.drag?.kind === 'pick' && S.drag.end === end) xy = S.drag.xy;
    if (fp && fp.query === S.activeQuery && fp.end === end) {
      xy = fp.xy_m;
      q = null;
      bad = true;
    }
    if (!xy) continue;
    out.push({ end, xy, q, bad, color: end === 'start' ? COLORS.start : COLORS.goal, label: end === 'start' ? 'S' : 'G' });
  }
  return out;
}

// ---- rendering --------------------------------------------------------------------------

function render() {
  const a = arm();
  const found = pathOk();
  const m = motion();
  const others = (S.answer?.summary?.queries ?? [])
    .filter((s, k) => k !== S.activeQuery && s.found && !S.failed)
    .map((s) => s.waypoints_rad);
  const showMeasured = found && m?.simulated;
  const mk = markers();
  drawWorkspace(wsCanvas, {
    view: wsView(),
    arm: a,
    shapes: shapes(),
    selected: S.selected,
    handles: S.tool === 'select' ? handles() : [],
    preview: S.preview,
    start: startQ(),
    goal: S.failed?.pick?.end === 'goal' ? null : goalQ(),
    path: found,
    otherPaths: others,
    measured: showMeasured ? m.measured_rad : null,
    now: nowQ(),
    markers: mk,
  });
  const boxes = (S.scene?.obstacles ?? [])
    .map((o, i) => ({ o, i }))
    .filter(({ o }) => o.kind === 'joint-box')
    .map(({ o, i }) => ({ min: o.min_rad, max: o.max_rad, selected: i === S.selected }));
  drawCSpace(csCanvas, {
    view: csView(),
    cs: S.cs,
    boxes,
    preview: S.csPreview,
    roadmap: $('show-roadmap').checked ? S.answer?.roadmap : null,
    path: found,
    otherPaths: others,
    measured: showMeasured ? m.measured_rad : null,
    now: nowQ(),
    markers: mk.filter((x) => x.q).map((x) => ({ ...x })),
  });
  renderPlots();
  renderStatus();
  renderSelection();
}

function renderPlots() {
  const m = found() ? motion() : null;
  const duration = m ? m.t_s.at(-1) : 0;
  const series = [];
  const err = [];
  if (m) {
    const col = ['#1f77b4', '#2b8a3e'];
    for (const j of [0, 1]) {
      series.push({ label: `q${j + 1} reference`, color: col[j], t: m.t_s, y: m.reference_rad.map((q) => q[j]) });
      if (m.simulated) series.push({ label: `q${j + 1} measured`, color: j ? '#e8590c' : '#d62728', dash: [4, 3], t: m.t_s, y: m.measured_rad.map((q) => q[j]) });
      if (m.simulated) err.push({ label: `e${j + 1}`, color: col[j], t: m.t_s, y: m.error_rad.map((e) => e[j]) });
    }
  }
  drawPlot($('plot-angles'), { title: 'joint angles (rad): reference and measured', yLabel: 'rad', series, now: S.t, duration });
  drawPlot($('plot-error'), {
    title: m && !m.simulated ? 'tracking error: press “run on the plant”' : 'tracking error, reference − true angle (rad)',
    yLabel: 'rad',
    series: err,
    now: S.t,
    duration: err.length ? duration : 0,
  });
  $('time').value = `${S.t.toFixed(2)} s`;
  $('scrub').value = duration ? Math.round((1000 * S.t) / duration) : 0;
}

function found() {
  return !!pathOk();
}

function setStatus(text, cls) {
  const el = $('status');
  el.textContent = text;
  el.className = cls;
}

function renderStatus() {
  if (S.failed) {
    setStatus(S.failed.error, 'bad');
    $('summary').textContent = '';
    return;
  }
  const s = qSummary();
  const sum = S.answer?.summary;
  if (!sum) return;
  if (!s) {
    setStatus('the scene has no queries', '');
  } else if (!s.found) {
    setStatus(`no path: ${s.reason}`, 'bad');
  } else {
    const run = s.run
      ? ` · ${s.run.plant} plant: max error ${s.run.max_abs_error_rad.map((e) => e.toFixed(4)).join(' / ')} rad, min clearance ${s.run.min_clearance_m === null ? '—' : `${(s.run.min_clearance_m * 1000).toFixed(1)} mm`}${s.run.collided ? ' (CONTACT)' : ''}`
      : '';
    setStatus(`path found by ${s.source}: ${s.waypoints_rad.length} waypoints, ${s.joint_length_rad.toFixed(3)} rad, tip ${s.tip_length_m.toFixed(3)} m${run}`, 'good');
  }
  const c = sum.cspace;
  const r = sum.roadmap;
  $('summary').textContent = `C-space ${c.shape[0]} × ${c.shape[1]} at ${c.resolution_deg}°, ${(100 * c.free_fraction).toFixed(1)} % free · roadmap ${r.nodes} nodes, ${r.edges} edges · server ${S.answer.server_ms.toFixed(1)} ms`;
}

// ---- the selection panel ----------------------------------------------------------------

const FIELDS = {
  circle: [['center_m', 0, 'x (m)'], ['center_m', 1, 'y (m)'], ['radius_m', null, 'radius (m)']],
  rect: [['center_m', 0, 'x (m)'], ['center_m', 1, 'y (m)'], ['size_m', 0, 'width (m)'], ['size_m', 1, 'height (m)'], ['angle_deg', null, 'angle (°)']],
  'joint-box': [['min_rad', 0, 'q1 min (rad)'], ['min_rad', 1, 'q2 min (rad)'], ['max_rad', 0, 'q1 max (rad)'], ['max_rad', 1, 'q2 max (rad)']],
};
let selRendered = null;

function renderSelection() {
  const o = S.scene?.obstacles?.[S.selected];
  $('delete').disabled = !o;
  $('sel-none').hidden = !!o;
  const box = $('sel-fields');
  const key = o ? `${S.selected}:${o.kind}` : null;
  if (key !== selRendered) {
    box.replaceChildren();
    selRendered = key;
    if (o) {
      const title = document.createElement('p');
      title.className = 'hint';
      title.textContent = `obstacles[${S.selected}] ${o.kind}${o.name ? ` "${o.name}"` : ''}`;
      box.append(title);
      for (const [field, idx, label] of FIELDS[o.kind] ?? []) {
        const l = document.createElement('label');
        l.textContent = label;
        const input = document.createElement('input');
        input.type = 'number';
        input.step = 'any';
        input.setAttribute('aria-label', `Obstacle ${label}`);
        input.dataset.field = field;
        input.dataset.idx = idx ?? '';
        input.addEventListener('change', () => {
          const ob = S.scene.obstacles[S.selected];
          const v = Number(input.value);
          if (!Number.isFinite(v)) return;
          if (input.dataset.idx === '') ob[field] = v;
          else ob[field] = ob[field].map((x, k) => (k === Number(input.dataset.idx) ? v : x));
          replan();
          render();
        });
        l.append(input);
        box.append(l);
      }
    }
  }
  if (o) {
    for (const input of box.querySelectorAll('input')) {
      if (document.activeElement === input) continue;
      const f = input.dataset.field;
      const v = input.dataset.idx === '' ? o[f] ?? 0 : o[f][Number(input.dataset.idx)];
      input.value = G.round(v, 4);
    }
  }
}

function deleteSelected() {
  if (S.selected === null || !S.scene.obstacles?.[S.selected]) return;
  S.scene.obstacles.splice(S.selected, 1);
  S.selected = null;
  replan();
  render();
}

// ---- pointer tools ----------------------------------------------------------------------

function pointer(canvas, e) {
  const r = canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

function near(view, a, b) {
  const pa = view.toPx(a);
  const pb = view.toPx(b);
  return Math.hypot(pa[0] - pb[0], pa[1] - pb[1]) <= HANDLE_PX;
}

const HINTS = {
  select: 'drag S/G, an obstacle or its handles; Delete removes the selection',
  circle: 'press at the centre, drag out the radius',
  rect: 'drag from one corner to the other',
  polygon: 'click the vertices; click the first one (or press Enter) to close',
  taught: 'click three points on the obstacle’s side, as the tip would touch it',
  'joint-box': 'drag a box in the C-space',
};

function setTool(t) {
  S.tool = t;
  S.points = [];
  S.preview = null;
  S.csPreview = null;
  $('tool-hint').textContent = HINTS[t];
  render();
}

function addObstacle(o) {
  S.scene.obstacles = S.scene.obstacles ?? [];
  S.scene.obstacles.push(o);
  S.selected = S.scene.obstacles.length - 1;
  replan();
}

function wsDown(e) {
  if (!S.scene || !arm()) return;
  const view = wsView();
  const p = view.toWorld(pointer(wsCanvas, e));
  wsCanvas.setPointerCapture(e.pointerId);
  if (S.tool === 'select') {
    const m = markers().find((x) => near(view, x.xy, p));
    if (m) {
      S.drag = { kind: 'pick', end: m.end, xy: p };
      sendPick();
      return;
    }
    const h = handles().find((x) => near(view, x.p, p));
    if (h) {
      S.drag = { kind: 'handle', handle: h };
      return;
    }
    const sh = shapes();
    const tol = HANDLE_PX / view.scale / 2;
    for (let i = sh.length - 1; i >= 0; i--) {
      if (G.hitShape(sh[i], p, tol)) {
        S.selected = i;
        let o = S.scene.obstacles[i];
        if (o.kind === 'taught-circle' && sh[i].circle) {
          // a moved taught circle is a circle at its new place
          o = { kind: 'circle', ...(o.name ? { name: o.name } : {}), center_m: sh[i].circle.center, radius_m: sh[i].circle.radius };
          S.drag = { kind: 'move', index: i, last: p, convert: o };
        } else if (['circle', 'rect', 'polygon'].includes(o.kind)) {
          S.drag = { kind: 'move', index: i, last: p };
        }
        render();
        return;
      }
    }
    S.selected = null;
    render();
  } else if (S.tool === 'circle') {
    S.drag = { kind: 'new-circle', center: p };
  } else if (S.tool === 'rect') {
    S.drag = { kind: 'new-rect', a: p };
  } else if (S.tool === 'polygon') {
    if (S.points.length >= 3 && near(view, S.points[0], p)) {
      closePolygon();
    } else {
      S.points.push(p);
      S.preview = { points: S.points, polyline: S.points };
      render();
    }
  } else if (S.tool === 'taught') {
    S.points.push(p);
    const c = S.points.length === 3 ? G.circleThrough(...S.points) : null;
    S.preview = { points: S.points, circle: c ? { center: c.center, radius: c.radius } : null };
    render();
    if (S.points.length === 3) teachCircle(S.points.slice());
  }
}

function closePolygon() {
  if (S.points.length >= 3) {
    addObstacle({ kind: 'polygon', vertices_m: S.points.map((p) => [G.round(p[0]), G.round(p[1])]) });
  }
  S.points = [];
  S.preview = null;
  render();
}

async function teachCircle(points) {
  const ans = await S.session.request('ik', withBase({ patch: patch(), xy_m: points, elbow: $('elbow').value }));
  S.points = [];
  S.preview = null;
  if (!ans.ok) {
    setStatus(`taught circle: ${ans.error}`, 'bad');
    render();
    return;
  }
  addObstacle({ kind: 'taught-circle', joints_rad: ans.joints_rad.map((q) => [G.round(q[0], 6), G.round(q[1], 6)]) });
  render();
}

function sendPick(d = S.drag) {
  replan({ pick: { query: S.activeQuery, end: d.end, xy_m: [G.round(d.xy[0], 5), G.round(d.xy[1], 5)], elbow: $('elbow').value } });
}

function wsMove(e) {
  const d = S.drag;
  if (!d) return;
  const view = wsView();
  const p = view.toWorld(pointer(wsCanvas, e));
  if (d.kind === 'pick') {
    d.xy = p;
    sendPick();
  } else if (d.kind === 'move') {
    if (d.convert) {
      S.scene.obstacles[d.index] = d.convert;
      d.convert = null;
    }
    const o = S.scene.obstacles[d.index];
    S.scene.obstacles[d.index] = roundObstacle(G.moveObstacle(o, [p[0] - d.last[0], p[1] - d.last[1]]));
    d.last = p;
    replan();
  } else if (d.kind === 'handle') {
    const o = S.scene.obstacles[S.selected];
    const h = d.handle;
    if (h.kind === 'radius') o.radius_m = G.round(Math.max(0.005, Math.hypot(p[0] - o.center_m[0], p[1] - o.center_m[1])));
    if (h.kind === 'size') {
      const a = ((o.angle_deg ?? 0) * Math.PI) / 180;
      const dx = p[0] - o.center_m[0];
      const dy = p[1] - o.center_m[1];
      const lx = Math.cos(a) * dx + Math.sin(a) * dy;
      const ly = -Math.sin(a) * dx + Math.cos(a) * dy;
      o.size_m = [G.round(Math.max(0.01, 2 * Math.abs(lx))), G.round(Math.max(0.01, 2 * Math.abs(ly)))];
    }
    if (h.kind === 'rotate') {
      o.angle_deg = G.round((Math.atan2(p[1] - o.center_m[1], p[0] - o.center_m[0]) * 180) / Math.PI - 90, 2);
    }
    if (h.kind === 'vertex') o.vertices_m[h.i] = [G.round(p[0]), G.round(p[1])];
    replan();
  } else if (d.kind === 'new-circle') {
    S.preview = { circle: { center: d.center, radius: Math.hypot(p[0] - d.center[0], p[1] - d.center[1]) } };
  } else if (d.kind === 'new-rect') {
    const c = [(d.a[0] + p[0]) / 2, (d.a[1] + p[1]) / 2];
    S.preview = { polyline: G.rectCorners(c, [Math.abs(p[0] - d.a[0]), Math.abs(p[1] - d.a[1])], 0), closed: true };
  }
  render();
}

function roundObstacle(o) {
  const r = (p) => [G.round(p[0]), G.round(p[1])];
  if (o.center_m) return { ...o, center_m: r(o.center_m) };
  if (o.vertices_m) return { ...o, vertices_m: o.vertices_m.map(r) };
  return o;
}

function wsUp(e) {
  const d = S.drag;
  S.drag = null;
  if (!d) return;
  const p = wsView().toWorld(pointer(wsCanvas, e));
  if (d.kind === 'new-circle') {
    S.preview = null;
    const r = Math.hypot(p[0] - d.center[0], p[1] - d.center[1]);
    if (r > 0.005) addObstacle({ kind: 'circle', center_m: [G.round(d.center[0]), G.round(d.center[1])], radius_m: G.round(r) });
  } else if (d.kind === 'new-rect') {
    S.preview = null;
    const w = Math.abs(p[0] - d.a[0]);
    const h = Math.abs(p[1] - d.a[1]);
    if (w > 0.005 && h > 0.005) {
      addObstacle({ kind: 'rect', center_m: [G.round((d.a[0] + p[0]) / 2), G.round((d.a[1] + p[1]) / 2)], size_m: [G.round(w), G.round(h)], angle_deg: 0 });
    }
  } else if (d.kind === 'pick') {
    d.xy = p;
    const t0 = performance.now();
    sendPick(d);
    S.pendingDragEnd = { id: S.lastRequest, t0 };
  } else {
    const t0 = performance.now();
    replan();
    S.pendingDragEnd = { id: S.lastRequest, t0 };
  }
  render();
}

function clampQ(q) {
  const lim = arm().joint_limits_rad;
  return [0, 1].map((j) => G.round(Math.min(lim[j][1], Math.max(lim[j][0], q[j])), 5));
}

function csDown(e) {
  if (!S.scene || !arm()) return;
  const view = csView();
  const q = view.toWorld(pointer(csCanvas, e));
  csCanvas.setPointerCapture(e.pointerId);
  if (S.tool === 'joint-box') {
    S.drag = { kind: 'new-box', a: clampQ(q) };
    return;
  }
  if (S.tool !== 'select') return;
  for (const end of ['start', 'goal']) {
    const mq = end === 'start' ? startQ() : goalQ();
    if (mq && near(view, mq, q)) {
      S.drag = { kind: 'cs-end', end };
      return;
    }
  }
  const obs = S.scene.obstacles ?? [];
  for (let i = obs.length - 1; i >= 0; i--) {
    const o = obs[i];
    if (o.kind === 'joint-box' && q[0] >= o.min_rad[0] && q[0] <= o.max_rad[0] && q[1] >= o.min_rad[1] && q[1] <= o.max_rad[1]) {
      S.selected = i;
      S.drag = { kind: 'move-box', index: i, last: q };
      render();
      return;
    }
  }
}

function csMove(e) {
  const d = S.drag;
  if (!d) return;
  const q = csView().toWorld(pointer(csCanvas, e));
  if (d.kind === 'cs-end') {
    S.unresolvedPick = null;
    if (S.failed?.pick) S.failed = null;
    const qq = clampQ(q);
    const qu = query();
    if (d.end === 'start') qu.start_rad = qq;
    else setGoal(qu, qq);
    replan();
  } else if (d.kind === 'move-box') {
    const o = S.scene.obstacles[d.index];
    const moved = G.moveJointBox(o, [q[0] - d.last[0], q[1] - d.last[1]]);
    moved.min_rad = moved.min_rad.map((v) => G.round(v, 5));
    moved.max_rad = moved.max_rad.map((v) => G.round(v, 5));
    S.scene.obstacles[d.index] = moved;
    d.last = q;
    replan();
  } else if (d.kind === 'new-box') {
    const b = clampQ(q);
    S.csPreview = { min: [Math.min(d.a[0], b[0]), Math.min(d.a[1], b[1])], max: [Math.max(d.a[0], b[0]), Math.max(d.a[1], b[1])] };
  }
  render();
}

function csUp(e) {
  const d = S.drag;
  S.drag = null;
  if (!d) return;
  if (d.kind === 'new-box') {
    const b = clampQ(csView().toWorld(pointer(csCanvas, e)));
    S.csPreview = null;
    const min = [Math.min(d.a[0], b[0]), Math.min(d.a[1], b[1])];
    const max = [Math.max(d.a[0], b[0]), Math.max(d.a[1], b[1])];
    if (max[0] - min[0] > 0.01 && max[1] - min[1] > 0.01) addObstacle({ kind: 'joint-box', min_rad: min, max_rad: max });
  } else {
    const t0 = performance.now();
    replan();
    S.pendingDragEnd = { id: S.lastRequest, t0 };
  }
  render();
}

// ---- replay -----------------------------------------------------------------------------

function play() {
  const m = motion();
  if (!m || S.playing) return;
  if (S.t >= m.t_s.at(-1)) S.t = 0;
  S.playing = true;
  let last = performance.now();
  const tick = (now) => {
    if (!S.playing) return;
    const mm = motion();
    if (!mm) {
      S.playing = false;
      return;
    }
    S.t = Math.min(mm.t_s.at(-1), S.t + (now - last) / 1000);
    last = now;
    render();
    if (S.t >= mm.t_s.at(-1)) S.playing = false;
    else requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

function step(dir) {
  const m = motion();
  if (!m) return;
  S.playing = false;
  const i = G.sampleIndex(m.t_s, S.t + 1e-9);
  const j = Math.max(0, Math.min(m.t_s.length - 1, i + dir));
  S.t = m.t_s[j];
  render();
}

// ---- settings and scene in/out ----------------------------------------------------------

const SETTINGS = [
  ['resolution', 'cspace', 'resolution_deg', 1.0, Number],
  ['margin', 'cspace', 'margin_m', 0.0, Number],
  ['method', 'search', 'method', 'astar', String],
  ['seed', 'roadmap', 'seed', 1, (v) => Math.trunc(Number(v))],
  ['plant', 'plant', 'preset', 'ideal', String],
  ['gains', 'control', 'preset', 'sim', String],
];

function fillSettings() {
  for (const [id, table, field, dflt] of SETTINGS) $(id).value = S.scene?.[table]?.[field] ?? dflt;
}

function fillQueries() {
  const sel = $('query');
  sel.replaceChildren();
  queries().forEach((q, k) => {
    const o = document.createElement('option');
    o.value = k;
    o.textContent = q.name ? `${k}: ${q.name}` : `query ${k}`;
    sel.append(o);
  });
  sel.value = S.activeQuery;
}

function useScene(scene, base, name) {
  S.scene = scene;
  S.base = base;
  S.name = name;
  S.dirty = {};
  S.selected = null;
  S.cs = null;
  S.failed = null;
  S.unresolvedPick = null;
  S.activeQuery = 0;
  if (!queries().length) {
    S.scene.queries = [{ name: 'added by the page', start_rad: [0.0, 0.0], goal_rad: [1.5708, -1.5708] }];
  }
  $('scene-name').textContent = scene.name ?? name;
  fillSettings();
  fillQueries();
  replan();
}

async function download() {
  const ans = await S.session.request('export', withBase({ patch: patch() }));
  if (!ans.ok) {
    setStatus(`cannot download: ${ans.error}`, 'bad');
    return;
  }
  const blob = new Blob([ans.toml], { type: 'application/toml' });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = 'scene.toml';
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function load(file) {
  const text = await file.text();
  const j = await S.session.request('load', { text });
  if (!j.ok) {
    setStatus(`cannot load ${file.name}: ${j.error}`, 'bad');
    return;
  }
  useScene(j.scene, text, file.name);
}

// ---- wiring -----------------------------------------------------------------------------

function wire() {
  wsCanvas.addEventListener('pointerdown', wsDown);
  wsCanvas.addEventListener('pointermove', wsMove);
  wsCanvas.addEventListener('pointerup', wsUp);
  wsCanvas.addEventListener('dblclick', () => S.tool === 'polygon' && closePolygon());
  csCanvas.addEventListener('pointerdown', csDown);
  csCanvas.addEventListener('pointermove', csMove);
  csCanvas.addEventListener('pointerup', csUp);
  for (const r of document.querySelectorAll('input[name=tool]')) r.addEventListener('change', () => setTool(r.value));
  $('delete').addEventListener('click', deleteSelected);
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === 'Delete' || e.key === 'Backspace') deleteSelected();
    if (e.key === 'Enter' && S.tool === 'polygon') closePolygon();
    if (e.key === 'Escape') setTool(S.tool);
  });
  for (const [id, table, field, , conv] of SETTINGS) {
    $(id).addEventListener('change', () => {
      const v = conv($(id).value);
      if (typeof v === 'number' && !Number.isFinite(v)) return;
      S.dirty[table] = { ...(S.dirty[table] ?? {}), [field]: v };
      S.scene[table] = { ...(S.scene[table] ?? {}), [field]: v };
      replan();
    });
  }
  $('show-roadmap').addEventListener('change', () => {
    replan();
    render();
  });
  $('query').addEventListener('change', () => {
    S.activeQuery = Number($('query').value);
    S.t = 0;
    render();
  });
  $('elbow').addEventListener('change', () => render());
  $('run-button').addEventListener('click', () => replan({ simulate: true }));
  $('play').addEventListener('click', play);
  $('pause').addEventListener('click', () => {
    S.playing = false;
  });
  $('step-back').addEventListener('click', () => step(-1));
  $('step-forward').addEventListener('click', () => step(1));
  $('scrub').addEventListener('input', () => {
    const m = motion();
    S.playing = false;
    S.t = m ? (Number($('scrub').value) / 1000) * m.t_s.at(-1) : 0;
    render();
  });
  $('download').addEventListener('click', download);
  $('load').addEventListener('change', () => {
    const f = $('load').files?.[0];
    if (f) load(f);
  });
  window.addEventListener('resize', render);
}

// pixel positions for tests and the benchmark: page coordinates of a workspace point or a
// configuration
S.px = {
  ws: (p) => {
    const r = wsCanvas.getBoundingClientRect();
    const [x, y] = wsView().toPx(p);
    return [r.left + x, r.top + y];
  },
  cs: (q) => {
    const r = csCanvas.getBoundingClientRect();
    const [x, y] = csView().toPx(q);
    return [r.left + x, r.top + y];
  },
};
S.exportToml = async () => (await S.session.request('export', withBase({ patch: patch() }))).toml;

async function main() {
  wire();
  setTool('select');
  const r = await fetch('/api/scene');
  const j = await r.json();
  if (!r.ok) {
    setStatus(j.error, 'bad');
    return;
  }
  const proto = location.protocol === 'https:' ? 'wss' : 'ws';
  S.session = new Session(`${proto}://${location.host}/api/ws`, {
    onPlan,
    onOther: (m) => m.ok === false && setStatus(m.error, 'bad'),
    onState: (s) => {
      $('connection').textContent = s === 'open' ? 'connected' : 'disconnected: reload the page';
    },
  });
  useScene(j.scene, null, j.name);
}

main();
