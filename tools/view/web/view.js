// lxguard view's page: the cloud (three.js), the CR editor, the objects, the stage images and
// the commands. Everything comes from the lxguard server on 127.0.0.1 (server.h).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import { TransformControls } from 'three/addons/TransformControls.js';

const $ = (id) => document.getElementById(id);
// What the browser test reads (tests/tools/view-browser-test.mjs): the shown frame and its data.
const lxg = (window.lxg = { frame: -1, status: null, objects: [], cloud: { frame: -1, total: 0, cr: 0, foreground: 0 },
                            shown: 0, cr: null, planHandle: null, timing: {} });

// ---------------------------------------------------------------------------------------------
// The cloud. Lidar axes (x right, y forward, z up, metres) shown as three's (x, z, -y).
const canvas = $('cloud');
// No antialiasing: multisampling is most of the cost of a frame on a laptop without a GPU (and
// in the headless test's software WebGL); points need none.
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
renderer.setPixelRatio(1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x0b0d10);
const camera = new THREE.PerspectiveCamera(55, 1, 0.1, 500);
camera.position.set(0, 14, 12);
const orbit = new OrbitControls(camera, canvas);
orbit.target.set(0, 0, -8);
orbit.update();
// Drawn on demand (a new sweep, the camera moved), not 60 times a second: software WebGL on a
// field laptop would otherwise take the CPU the lidar's stream needs.
let redraw = true;
const requestDraw = () => { redraw = true; };
orbit.addEventListener('change', requestDraw);
scene.add(new THREE.GridHelper(60, 60, 0x334455, 0x1c232b));
scene.add(new THREE.AxesHelper(1.5));

const cloudGeometry = new THREE.BufferGeometry();
const cloud = new THREE.Points(cloudGeometry, new THREE.PointsMaterial({ size: 2.5, sizeAttenuation: false, vertexColors: true }));
scene.add(cloud);
const kColours = [[0.35, 0.42, 0.5], [0.85, 0.85, 0.85], [1.0, 0.5, 0.1]];  // outside, static, foreground

const crMesh = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(1, 1, 1)),
                                      new THREE.LineBasicMaterial({ color: 0x33ccff }));
scene.add(crMesh);
// The CR box in 3D: drag the gizmo's arrows to move it, or its handles to resize it (buttons
// "move" / "resize", keys m / r); the numbers and the top view follow.
const gizmo = new TransformControls(camera, canvas);
gizmo.attach(crMesh);
gizmo.setMode('translate');
scene.add(gizmo.getHelper());
gizmo.addEventListener('change', requestDraw);
gizmo.addEventListener('dragging-changed', (e) => { orbit.enabled = !e.value; });
gizmo.addEventListener('objectChange', () => {
  const p = crMesh.position, k = crMesh.scale;
  setCr({ x0: (p.x - k.x / 2) * 1000, x1: (p.x + k.x / 2) * 1000, y0: (-p.z - k.z / 2) * 1000, y1: (-p.z + k.z / 2) * 1000,
          z0: (p.y - k.y / 2) * 1000, z1: (p.y + k.y / 2) * 1000 });
});
const setGizmoMode = (mode) => {
  gizmo.setMode(mode);
  $('cr-move').classList.toggle('on', mode === 'translate');
  $('cr-resize').classList.toggle('on', mode === 'scale');
  requestDraw();
};
$('cr-move').onclick = () => setGizmoMode('translate');
$('cr-resize').onclick = () => setGizmoMode('scale');
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' || e.target.tagName === 'TEXTAREA') return;
  if (e.key === 'm') setGizmoMode('translate');
  if (e.key === 'r') setGizmoMode('scale');
});
const objectGroup = new THREE.Group();
scene.add(objectGroup);

function toThree(x, y, z) { return new THREE.Vector3(x, z, -y); }

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); requestDraw(); });
function animate() {
  requestAnimationFrame(animate);
  if (!redraw) return;
  redraw = false;
  const t = performance.now();
  renderer.render(scene, camera);
  lxg.timing.render_ms = performance.now() - t;
}
resize();
animate();

function idSprite(text) {
  const c = document.createElement('canvas');
  c.width = 64; c.height = 32;
  const g = c.getContext('2d');
  g.fillStyle = '#000a'; g.fillRect(0, 0, 64, 32);
  g.fillStyle = '#4f4'; g.font = 'bold 24px sans-serif'; g.fillText(text, 6, 24);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
  s.scale.set(1.2, 0.6, 1);
  return s;
}

function showObjects(objects) {
  objectGroup.clear();
  const body = $('objects').querySelector('tbody');
  body.innerHTML = '';
  for (const o of objects) {
    const [x0, y0, z0, x1, y1, z1] = o.bbox_mm.map((v) => v / 1000);
    const box = new THREE.Box3(toThree(x0, y1, z0), toThree(x1, y0, z1));
    objectGroup.add(new THREE.Box3Helper(box, 0x44ff44));
    const c = toThree(...o.centroid_mm.map((v) => v / 1000));
    const label = idSprite(String(o.id));
    label.position.copy(toThree(x0, (y0 + y1) / 2, z1 + 0.5));
    objectGroup.add(label);
    const v = toThree(...o.velocity_mm_s.map((q) => q / 1000));
    if (v.length() > 0.05) objectGroup.add(new THREE.ArrowHelper(v.clone().normalize(), c, v.length(), 0x44ff44));
    const tr = document.createElement('tr');
    tr.dataset.id = o.id;
    for (const cell of [o.id, o.centroid_mm.join(', '), o.size_mm.join(' x '), o.velocity_mm_s.join(', '), o.points]) {
      const td = document.createElement('td');
      td.textContent = cell;
      tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  lxg.objects = objects;
  requestDraw();
}

function showPoints(buffer, frame) {
  const f = new Float32Array(buffer);
  const n = f.length / 4;
  const pos = new Float32Array(n * 3), col = new Float32Array(n * 3);
  let cr = 0, fg = 0;
  for (let i = 0; i < n; ++i) {
    const x = f[4 * i], y = f[4 * i + 1], z = f[4 * i + 2], k = f[4 * i + 3];
    pos[3 * i] = x; pos[3 * i + 1] = z; pos[3 * i + 2] = -y;
    const c = kColours[k] || kColours[0];
    col[3 * i] = c[0]; col[3 * i + 1] = c[1]; col[3 * i + 2] = c[2];
    if (k >= 1) ++cr;
    if (k === 2) ++fg;
  }
  cloudGeometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  cloudGeometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  cloudGeometry.computeBoundingSphere();
  lxg.points = f;
  lxg.cloud = { frame, total: n, cr, foreground: fg };
  requestDraw();
  drawPlan();
}

// ---------------------------------------------------------------------------------------------
// The config and the CR editor (numbers, the 3D box and a top view to drag on).
let config = null;
const crInputs = ['x0', 'x1', 'y0', 'y1', 'z0', 'z1'].map((k) => $('cr-' + k));

function crFromConfig() {
  const c = config.cr_mm;
  return { x0: c.x[0], x1: c.x[1], y0: c.y[0], y1: c.y[1], z0: c.z[0], z1: c.z[1] };
}
function setCr(cr, fromInputs) {
  for (const k of Object.keys(cr)) cr[k] = Math.round(cr[k]);
  config.cr_mm = { x: [cr.x0, cr.x1], y: [cr.y0, cr.y1], z: [cr.z0, cr.z1] };
  lxg.cr = cr;
  if (!fromInputs) ['x0', 'x1', 'y0', 'y1', 'z0', 'z1'].forEach((k, i) => { crInputs[i].value = cr[k]; });
  $('config').value = JSON.stringify(config, null, 1);
  const lo = toThree(cr.x0 / 1000, cr.y1 / 1000, cr.z0 / 1000), hi = toThree(cr.x1 / 1000, cr.y0 / 1000, cr.z1 / 1000);
  crMesh.position.copy(lo.clone().add(hi).multiplyScalar(0.5));
  crMesh.scale.set(Math.max(0.01, hi.x - lo.x), Math.max(0.01, hi.y - lo.y), Math.max(0.01, hi.z - lo.z));
  requestDraw();
  drawPlan();
}
crInputs.forEach((input) => input.addEventListener('change', () => {
  const cr = {};
  ['x0', 'x1', 'y0', 'y1', 'z0', 'z1'].forEach((k, i) => { cr[k] = Number(crInputs[i].value); });
  setCr(cr, true);
}));
$('config').addEventListener('change', () => {
  try {
    config = JSON.parse($('config').value);
    setCr(crFromConfig());
    showError('');
  } catch (e) { showError('config: not JSON: ' + e.message); }
});

// Top view: metres to canvas pixels over a fixed window around the CR (so dragging is stable).
const plan = $('plan'), pg = plan.getContext('2d');
let planWindow = null;
function planFit() {
  const cr = lxg.cr;
  const x0 = Math.min(cr.x0 / 1000, -20) - 3, x1 = Math.max(cr.x1 / 1000, 20) + 3;
  const y0 = Math.min(cr.y0 / 1000, 0) - 3, y1 = Math.max(cr.y1 / 1000, 20) + 3;
  const s = Math.min(plan.width / (x1 - x0), plan.height / (y1 - y0));
  planWindow = { x0, y0, s, cx: (plan.width - s * (x1 - x0)) / 2, cy: (plan.height - s * (y1 - y0)) / 2 };
}
const toPlan = (x_m, y_m) => [planWindow.cx + (x_m - planWindow.x0) * planWindow.s,
                              plan.height - planWindow.cy - (y_m - planWindow.y0) * planWindow.s];
const fromPlan = (px, py) => [(px - planWindow.cx) / planWindow.s + planWindow.x0,
                              (plan.height - planWindow.cy - py) / planWindow.s + planWindow.y0];
function drawPlan() {
  if (!lxg.cr) return;
  if (!planWindow) planFit();
  const t = performance.now();
  // The points as one image (a fillRect per point would be thousands of GPU draws a sweep).
  const img = pg.createImageData(plan.width, plan.height);
  const px = new Uint32Array(img.data.buffer);
  px.fill(0xff000000);
  const f = lxg.points;
  const packed = kColours.map((c) => 0xff000000 | (Math.round(c[2] * 255) << 16) | (Math.round(c[1] * 255) << 8) |
                                     Math.round(c[0] * 255));
  if (f) for (let i = 0; i < f.length; i += 4) {
    const [x, y] = toPlan(f[i], f[i + 1]);
    const xi = Math.floor(x), yi = Math.floor(y);
    if (xi >= 0 && yi >= 0 && xi < plan.width && yi < plan.height) px[yi * plan.width + xi] = packed[f[i + 3]] ?? packed[0];
  }
  pg.putImageData(img, 0, 0);
  const cr = lxg.cr;
  const [ax, ay] = toPlan(cr.x0 / 1000, cr.y1 / 1000), [bx, by] = toPlan(cr.x1 / 1000, cr.y0 / 1000);
  pg.strokeStyle = '#3cf'; pg.lineWidth = 2; pg.strokeRect(ax, ay, bx - ax, by - ay);
  pg.fillStyle = '#3cf';
  const handles = planHandles();
  for (const h of Object.values(handles)) pg.fillRect(h[0] - 4, h[1] - 4, 8, 8);
  const [sx, sy] = toPlan(0, 0);
  pg.fillStyle = '#f33'; pg.fillRect(sx - 3, sy - 3, 6, 6);  // the lidar
  lxg.timing.plan_ms = performance.now() - t;
}
// The drag handles (canvas pixels): the middle of each edge, and the centre to move the box.
function planHandles() {
  const cr = lxg.cr;
  const xm = (cr.x0 + cr.x1) / 2000, ym = (cr.y0 + cr.y1) / 2000;
  return { x0: toPlan(cr.x0 / 1000, ym), x1: toPlan(cr.x1 / 1000, ym), y0: toPlan(xm, cr.y0 / 1000),
           y1: toPlan(xm, cr.y1 / 1000), move: toPlan(xm, ym) };
}
// For the browser test: a handle's position in page pixels.
lxg.planHandle = (name) => {
  const r = plan.getBoundingClientRect(), h = planHandles()[name];
  return { x: r.left + h[0] * r.width / plan.width, y: r.top + h[1] * r.height / plan.height };
};
let drag = null;
function canvasXY(e) {
  const r = plan.getBoundingClientRect();
  return [(e.clientX - r.left) * plan.width / r.width, (e.clientY - r.top) * plan.height / r.height];
}
plan.addEventListener('mousedown', (e) => {
  if (!lxg.cr) return;
  const [px, py] = canvasXY(e);
  let best = null, bestD = 10;
  for (const [name, h] of Object.entries(planHandles())) {
    const d = Math.hypot(h[0] - px, h[1] - py);
    if (d < bestD) { best = name; bestD = d; }
  }
  const [mx, my] = fromPlan(px, py);
  const cr = lxg.cr;
  if (!best && mx * 1000 > cr.x0 && mx * 1000 < cr.x1 && my * 1000 > cr.y0 && my * 1000 < cr.y1) best = 'move';
  if (best) drag = { name: best, start: [mx, my], cr: { ...cr } };
});
window.addEventListener('mousemove', (e) => {
  if (!drag) return;
  const [mx, my] = fromPlan(...canvasXY(e));
  const dx = (mx - drag.start[0]) * 1000, dy = (my - drag.start[1]) * 1000;
  const cr = { ...drag.cr };
  if (drag.name === 'move') { cr.x0 += dx; cr.x1 += dx; cr.y0 += dy; cr.y1 += dy; }
  else if (drag.name === 'x0') cr.x0 = Math.min(cr.x0 + dx, cr.x1 - 100);
  else if (drag.name === 'x1') cr.x1 = Math.max(cr.x1 + dx, cr.x0 + 100);
  else if (drag.name === 'y0') cr.y0 = Math.min(cr.y0 + dy, cr.y1 - 100);
  else if (drag.name === 'y1') cr.y1 = Math.max(cr.y1 + dy, cr.y0 + 100);
  // Whole 10 cm steps: what a person types, and stable numbers for the saved file.
  for (const k of ['x0', 'x1', 'y0', 'y1']) if (k.startsWith(drag.name[0]) || drag.name === 'move') cr[k] = Math.round(cr[k] / 100) * 100;
  setCr(cr);
});
window.addEventListener('mouseup', () => { drag = null; });

// ---------------------------------------------------------------------------------------------
// Status, stream and commands.
function showError(text) { $('error').hidden = !text; $('error').textContent = text; }
function result(text) { $('action-result').textContent = text; }

async function post(path, body) {
  const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const j = await r.json();
  if (!j.ok) { showError(j.error); result(''); }
  else showError('');
  return j;
}
const control = (body) => post('/api/control', body);
$('play').onclick = () => control({ action: 'play', speed: Number($('speed').value) });
$('pause').onclick = () => control({ action: 'pause' });
$('step').onclick = () => control({ action: 'step' });
$('timeline').onchange = () => control({ action: 'seek', frame: Number($('timeline').value) });
$('calibrate').onclick = async () => {
  const j = await control({ action: 'calibrate', sweeps: Number($('cal-n').value) });
  if (j.ok) result('calibrating from the next sweep');
};
function editedConfig() {
  try { return JSON.parse($('config').value); } catch (e) { showError('config: not JSON: ' + e.message); return null; }
}
$('apply').onclick = async () => {
  const c = editedConfig();
  if (!c) return;
  const r = await fetch('/api/config', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(c) });
  const j = await r.json();
  if (!j.ok) showError(j.error); else { showError(''); result('applied'); }
};
$('save').onclick = async () => {
  const c = editedConfig();
  if (!c) return;
  const j = await post('/api/save', { path: $('save-path').value, config: c });
  if (j.ok) result('saved ' + j.path + ' (and applied)');
  lxg.saved = j;
};

// The stage images of the shown frame: one figure per stage, kept, only their sources change.
function showStages(status) {
  const stages = $('stages');
  const names = status.stages.map((x) => x.name).join(',');
  if (stages.dataset.names !== names) {
    stages.innerHTML = '';
    for (const s of status.stages) {
      const fig = document.createElement('figure');
      const img = document.createElement('img');
      img.alt = s.name;
      fig.appendChild(img);
      const cap = document.createElement('figcaption');
      cap.textContent = s.name + ': ' + s.what;
      fig.appendChild(cap);
      stages.appendChild(fig);
    }
    stages.dataset.names = names;
  }
  const imgs = stages.querySelectorAll('img');
  status.stages.forEach((s, i) => {
    imgs[i].src = `/api/stage/${s.name}.png?frame=${status.frame}`;
    imgs[i].nextSibling.textContent = s.name + ': ' + s.what;
  });
}

let fetching = false, wanted = null, shownTimes = [];
async function fetchFrame(status) {
  if (fetching) { wanted = status; return; }  // never queue behind: show the newest
  fetching = true;
  try {
    const t0 = performance.now();
    const r = await fetch('/api/points');
    const frame = Number(r.headers.get('X-Frame'));
    const buffer = await r.arrayBuffer();
    const t1 = performance.now();
    showPoints(buffer, frame);
    showObjects(status.report ? status.report.objects : []);
    lxg.timing.fetch_ms = t1 - t0;
    lxg.timing.show_ms = performance.now() - t1;
    showStages(status);
    lxg.frame = status.frame;
    lxg.shown += 1;
    const now = performance.now();
    shownTimes.push(now);
    shownTimes = shownTimes.filter((t) => now - t < 2000);
    $('fps').textContent = (shownTimes.length / 2).toFixed(1);
  } finally {
    fetching = false;
    if (wanted) { const w = wanted; wanted = null; fetchFrame(w); }
  }
}

function showStatus(s) {
  lxg.status = s;
  $('frame').textContent = s.frame;
  $('total').textContent = s.total_frames >= 0 ? s.total_frames : 'live';
  $('source').textContent = s.source + (s.playing ? ' · playing' : ' · paused') + (s.ended ? ' · ended' : '');
  $('cr-points').textContent = s.report ? s.report.cr_points : '-';
  const r = s.report;
  $('state').textContent = r ? r.state : (s.frame < 0 ? 'before the first frame' : '-');
  $('state').className = r && r.state === 'fault' ? 'state-fault' : '';
  $('alarm').textContent = r ? (r.alarm ? 'ALARM' : 'clear') : '-';
  $('alarm').className = r && r.alarm ? 'alarm-on' : '';
  $('fault').textContent = r && r.fault ? r.fault + ': ' + r.fault_reason : 'none';
  if (s.error) showError(s.error);
  $('note').hidden = !s.note;
  $('note').textContent = s.note;
  const t = $('timeline');
  t.disabled = s.live;
  t.max = Math.max(0, s.total_frames - 1);
  if (document.activeElement !== t) t.value = s.frame;
  if (s.frame !== lxg.frame || s.frame < 0) fetchFrame(s);
}

async function start() {
  config = await (await fetch('/api/config')).json();
  setCr(crFromConfig());
  // The sweeps a calibration takes under this config (golden mode: one).
  $('cal-n').value = config.background.mode === 'golden' ? 1 : config.background.calibration_frames;
  planFit();
  drawPlan();
  showStatus(await (await fetch('/api/status')).json());
  const events = new EventSource('/api/events');
  events.onmessage = (e) => showStatus(JSON.parse(e.data));
  events.onerror = () => showError('lost the connection to lxguard view (is it still running?)');
  events.onopen = () => { if ($('error').textContent.startsWith('lost the connection')) showError(''); };
  lxg.ready = true;
}
start();
