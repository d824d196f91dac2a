#include "coordinator/view/view_page.h"

namespace swarm::view {
namespace {

// The page. Drawing: world y up; agents as headed triangles with their trail, each slot
// r_i* = VL1 + d_i h(Theta_B + alpha_i) (docs/math.md section 2) as a ring in the agent's
// colour joined to it by a dashed line, VL1 and VL2 as squares, frame B's axes at VL1,
// sensor footprints and the target (VL1) in surveillance runs.
constexpr std::string_view kPage = R"PAGE(<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>swarmform view</title>
<link rel="icon" href="data:,">
<style>
html,body{margin:0;height:100%;background:#10141a;color:#d8dee9;font:13px/1.35 sans-serif}
#main{display:flex;height:100%}
#world{flex:1;min-width:0;display:block;cursor:grab}
#side{width:330px;display:flex;flex-direction:column;border-left:1px solid #2b3240;padding:8px;box-sizing:border-box}
h1{font-size:15px;margin:0 0 6px} h2{font-size:13px;margin:8px 0 4px;color:#a3b1c6}
table{border-collapse:collapse;width:100%} td{padding:1px 4px;vertical-align:top} td:first-child{color:#8895a7;white-space:nowrap}
#replay{margin:6px 0} #replay[hidden]{display:none} #seek{width:100%}
button,select{background:#232a36;color:#d8dee9;border:1px solid #3b4556;border-radius:3px;padding:2px 8px}
#sparkwrap{flex:1;overflow-y:auto;border:1px solid #2b3240;min-height:80px}
#legend{color:#8895a7;font-size:12px} .lost{color:#ff6b6b} .ok{color:#7bd88f}
#tip{position:fixed;pointer-events:none;background:#232a36;border:1px solid #3b4556;border-radius:3px;padding:4px 6px;font-size:12px;white-space:pre}
</style></head>
<body><div id="tip" hidden></div><div id="main"><canvas id="world"></canvas>
<div id="side">
<h1 id="title">swarmform view</h1>
<table id="facts"></table>
<div id="replay" hidden><button id="play">pause</button>
<select id="speed"><option value="0.25">0.25x</option><option value="1" selected>1x</option><option value="4">4x</option><option value="16">16x</option></select>
<input type="range" id="seek" min="0" max="0" value="0"></div>
<div id="legend">&#9650; agent &amp; trail &middot; &#9675; its slot &middot; &#9632; VL1 &middot; &#9633; VL2 &middot; x<sub>B</sub>, y<sub>B</sub>: frame B. Hover: an agent and its slot (d, &alpha;). Wheel: zoom, drag: pan, double-click: fit.</div>
<h2>pos_err per agent (log scale, last <span id="histspan">-</span>)</h2>
<div id="sparkwrap"><canvas id="spark"></canvas></div>
</div></div>
<script>
(function () {
'use strict';
const MAX_ROWS = 480, TRAIL_ROWS = 60, SPARK_ROWS = 120;
const S = {init: null, frame: null, hist: [], nextRow: 0, frames: 0, bytes: 0, lastBytes: 0,
           rateT: performance.now(), rateN: 0, fps: 0, ended: false, connected: false,
           replay: {index: 0, playing: true, busy: false, pos: 0}};
const V = {auto: true, cx: 0, cy: 0, scale: 5, drag: null};
const world = document.getElementById('world'), spark = document.getElementById('spark');
const wctx = world.getContext('2d'), sctx = spark.getContext('2d');
let drawPending = false, sparkDirty = true;

function colour(i, alpha) { return 'hsla(' + ((i * 137.508) % 360).toFixed(1) + ',75%,62%,' + alpha + ')'; }
function fmt(v, d) { return v === null || v === undefined || !isFinite(v) ? '-' : v.toFixed(d); }
function esc(s) { return String(s).replace(/[&<>"]/g, c => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'}[c])); }

function addHistory(rows) {
  for (const r of rows || []) {
    if (r[0] < S.nextRow) continue;
    S.hist.push(r);
    S.nextRow = r[0] + 1;
    sparkDirty = true;
  }
  if (S.init && S.init.mode === 'live' && S.hist.length > MAX_ROWS) S.hist.splice(0, S.hist.length - MAX_ROWS);
}

function onInit(init) {
  S.init = init; S.hist = []; S.nextRow = 0; S.slots = {epoch: init.epoch, slots: init.slots || []};
  addHistory(init.hist);
  document.getElementById('title').textContent = 'swarmform view: ' + init.scenario;
  document.title = 'swarmform: ' + init.scenario;
  sparkDirty = true;
}

function onFrame(frame, bytes) {
  // Live frames carry slots only when the epoch changes: the page keeps the newest.
  if (frame.slots) S.slots = {epoch: frame.epoch, slots: frame.slots};
  else frame.slots = S.slots && S.slots.epoch === frame.epoch ? S.slots.slots : [];
  S.frame = frame; S.frames++; S.bytes += bytes; S.lastBytes = bytes; S.rateN++;
  addHistory(frame.hist);
  const now = performance.now();
  if (now - S.rateT >= 1000) { S.fps = S.rateN * 1000 / (now - S.rateT); S.rateN = 0; S.rateT = now; }
  requestDraw();
}

function requestDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); });
}

// ---- view transform
function resize() {
  const dpr = window.devicePixelRatio || 1;
  const w = world.clientWidth, h = world.clientHeight;
  if (world.width !== Math.round(w * dpr) || world.height !== Math.round(h * dpr)) {
    world.width = Math.round(w * dpr); world.height = Math.round(h * dpr);
  }
  wctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return [w, h];
}
function sx(x, w) { return w / 2 + (x - V.cx) * V.scale; }
function sy(y, h) { return h / 2 - (y - V.cy) * V.scale; }

function slotPoint(f, i) {
  const s = f.slots[i];
  if (!s || !f.leader) return null;
  const a = f.leader[4] + s[1];
  return [f.leader[0] + s[0] * Math.cos(a), f.leader[1] + s[0] * Math.sin(a)];
}

function fit(f, w, h) {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const add = (x, y) => { if (isFinite(x) && isFinite(y)) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); } };
  f.agents.forEach((a, i) => { if (a) add(a[0], a[1]); const p = slotPoint(f, i); if (p) add(p[0], p[1]); });
  if (f.leader) { add(f.leader[0], f.leader[1]); add(f.leader[2], f.leader[3]); }
  if (!isFinite(x0)) return;
  const pad = S.init && S.init.sensor ? S.init.sensor.l_max : 5;
  x0 -= pad; x1 += pad; y0 -= pad; y1 += pad;
  const want = Math.min(w / (x1 - x0), h / (y1 - y0));
  const inside = sx(x0, w) >= 0 && sx(x1, w) <= w && sy(y1, h) >= 0 && sy(y0, h) <= h;
  // Refit only when something leaves the picture or it has become much too small: a
  // steady picture, not one that breathes with every frame.
  if (!inside || V.scale < want / 3) { V.cx = (x0 + x1) / 2; V.cy = (y0 + y1) / 2; V.scale = want * 0.8; }
}

// ---- drawing
function draw() {
  const [w, h] = resize();
  wctx.fillStyle = '#10141a'; wctx.fillRect(0, 0, w, h);
  const f = S.frame;
  if (!f) { wctx.fillStyle = '#8895a7'; wctx.fillText(S.connected ? 'waiting for the first frame' : 'connecting', 12, 20); updateFacts(); return; }
  if (V.auto) fit(f, w, h);
  drawGrid(w, h);
  const sensor = S.init && S.init.sensor;
  if (sensor) f.agents.forEach((a, i) => { if (a) drawFootprint(a, sensor, w, h); });
  drawTrails(f, w, h);
  f.agents.forEach((a, i) => {
    const p = slotPoint(f, i);
    if (!p) return;
    const px = sx(p[0], w), py = sy(p[1], h);
    if (a) {
      wctx.strokeStyle = colour(i, 0.35); wctx.setLineDash([3, 3]); wctx.lineWidth = 1;
      wctx.beginPath(); wctx.moveTo(sx(a[0], w), sy(a[1], h)); wctx.lineTo(px, py); wctx.stroke();
      wctx.setLineDash([]);
    }
    wctx.strokeStyle = colour(i, 0.9); wctx.lineWidth = 1.5;
    wctx.beginPath(); wctx.arc(px, py, 5, 0, 2 * Math.PI); wctx.stroke();
  });
  if (f.leader) drawLeaders(f, w, h, !!sensor);
  f.agents.forEach((a, i) => { if (a) drawAgent(a, i, w, h); });
  drawScale(w, h);
  updateTip(w, h);
  updateFacts();
  if (sparkDirty) drawSparklines();
}

function drawGrid(w, h) {
  const step = niceStep(80 / V.scale);
  wctx.strokeStyle = '#1b212b'; wctx.lineWidth = 1; wctx.beginPath();
  const xa = V.cx - w / 2 / V.scale, xb = V.cx + w / 2 / V.scale;
  const ya = V.cy - h / 2 / V.scale, yb = V.cy + h / 2 / V.scale;
  for (let x = Math.ceil(xa / step) * step; x <= xb; x += step) { wctx.moveTo(sx(x, w), 0); wctx.lineTo(sx(x, w), h); }
  for (let y = Math.ceil(ya / step) * step; y <= yb; y += step) { wctx.moveTo(0, sy(y, h)); wctx.lineTo(w, sy(y, h)); }
  wctx.stroke();
}
function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw))), m = raw / p;
  return (m < 2 ? 2 : m < 5 ? 5 : 10) * p;
}
function drawScale(w, h) {
  const step = niceStep(80 / V.scale), px = step * V.scale;
  wctx.strokeStyle = '#8895a7'; wctx.fillStyle = '#8895a7'; wctx.lineWidth = 2;
  wctx.beginPath(); wctx.moveTo(12, h - 14); wctx.lineTo(12 + px, h - 14); wctx.stroke();
  wctx.fillText(step + ' m', 16 + px, h - 10);
}

function drawTrails(f, w, h) {
  // Rows up to the frame's time (a replay seeks back), the newest TRAIL_ROWS of them.
  let end = S.hist.length;
  while (end > 0 && S.hist[end - 1][1] > f.t + 1e-9) end--;
  const start = Math.max(0, end - TRAIL_ROWS);
  if (end - start < 1) return;
  wctx.lineWidth = 1;
  for (let i = 0; i < f.agents.length; i++) {
    wctx.strokeStyle = colour(i, 0.45); wctx.beginPath();
    let open = false;
    for (let r = start; r < end; r++) {
      const x = S.hist[r][2 + 3 * i], y = S.hist[r][3 + 3 * i];
      if (x === null || y === null) { open = false; continue; }
      if (open) wctx.lineTo(sx(x, w), sy(y, h)); else { wctx.moveTo(sx(x, w), sy(y, h)); open = true; }
    }
    const a = f.agents[i];
    if (a && open) wctx.lineTo(sx(a[0], w), sy(a[1], h));
    wctx.stroke();
  }
}

function drawFootprint(a, s, w, h) {
  const axis = a[2] + s.mount, half = s.gamma / 2, x = sx(a[0], w), y = sy(a[1], h);
  wctx.beginPath();
  // Canvas angles run clockwise (y down): negate.
  wctx.arc(x, y, s.l_max * V.scale, -(axis - half), -(axis + half), true);
  wctx.arc(x, y, s.l_min * V.scale, -(axis + half), -(axis - half), false);
  wctx.closePath();
  wctx.fillStyle = (a[4] & 2) ? 'rgba(123,216,143,0.22)' : 'rgba(136,149,167,0.10)';
  wctx.fill();
}

function drawLeaders(f, w, h, surveillance) {
  const l = f.leader, x1 = sx(l[0], w), y1 = sy(l[1], h), x2 = sx(l[2], w), y2 = sy(l[3], h);
  // Frame B: x_B along Theta_B (towards VL2), y_B a quarter turn left of it.
  const len = Math.max(30, Math.hypot(x2 - x1, y2 - y1));
  const axes = [[l[4], 'x_B', '#e5c07b'], [l[4] + Math.PI / 2, 'y_B', '#c678dd']];
  wctx.lineWidth = 1.5;
  for (const [ang, name, col] of axes) {
    const ex = x1 + len * Math.cos(ang), ey = y1 - len * Math.sin(ang);
    wctx.strokeStyle = col; wctx.beginPath(); wctx.moveTo(x1, y1); wctx.lineTo(ex, ey); wctx.stroke();
    wctx.fillStyle = col; wctx.fillText(name, ex + 3, ey - 3);
  }
  wctx.fillStyle = '#e06c75'; wctx.fillRect(x1 - 5, y1 - 5, 10, 10);
  wctx.fillText(surveillance ? 'VL1 = target' : 'VL1', x1 + 7, y1 + 14);
  if (surveillance) {
    wctx.strokeStyle = '#e06c75'; wctx.lineWidth = 2; wctx.beginPath();
    wctx.arc(x1, y1, 9, 0, 2 * Math.PI); wctx.stroke();
  }
  wctx.strokeStyle = '#61afef'; wctx.lineWidth = 2; wctx.strokeRect(x2 - 5, y2 - 5, 10, 10);
  wctx.fillStyle = '#61afef'; wctx.fillText('VL2', x2 + 7, y2 + 14);
}

function drawAgent(a, i, w, h) {
  const x = sx(a[0], w), y = sy(a[1], h), th = -a[2], r = 8;
  const alive = (a[4] & 1) !== 0;
  wctx.beginPath();
  wctx.moveTo(x + r * Math.cos(th), y + r * Math.sin(th));
  wctx.lineTo(x + r * 0.6 * Math.cos(th + 2.5), y + r * 0.6 * Math.sin(th + 2.5));
  wctx.lineTo(x + r * 0.6 * Math.cos(th - 2.5), y + r * 0.6 * Math.sin(th - 2.5));
  wctx.closePath();
  wctx.fillStyle = alive ? colour(i, 1) : '#59606b'; wctx.fill();
  if (!alive) {
    wctx.strokeStyle = '#ff6b6b'; wctx.lineWidth = 2; wctx.beginPath();
    wctx.moveTo(x - 6, y - 6); wctx.lineTo(x + 6, y + 6); wctx.moveTo(x + 6, y - 6); wctx.lineTo(x - 6, y + 6); wctx.stroke();
  }
  if (S.frame.agents.length <= 40 || V.scale > 8) { wctx.fillStyle = '#d8dee9'; wctx.fillText(String(i + 1), x + 8, y - 6); }
}

// The agent under the pointer: its state and its slot, (d, alpha) and where that is.
let hover = null;
function updateTip(w, h) {
  const tip = document.getElementById('tip'), f = S.frame;
  if (!hover || !f) { tip.hidden = true; return; }
  let best = -1, bestD = 14;
  f.agents.forEach((a, i) => {
    if (!a) return;
    const d = Math.hypot(sx(a[0], w) - hover[0], sy(a[1], h) - hover[1]);
    if (d < bestD) { bestD = d; best = i; }
  });
  if (best < 0) { tip.hidden = true; return; }
  const a = f.agents[best], s = f.slots[best], p = slotPoint(f, best);
  tip.textContent = 'agent ' + (best + 1) + ((a[4] & 1) ? '' : ' (lost)') + ((a[4] & 2) ? ', sees the target' : '') +
    '\nx ' + fmt(a[0], 3) + ' m, y ' + fmt(a[1], 3) + ' m, theta ' + fmt(a[2], 3) + ' rad' +
    '\npos_err ' + fmt(a[3], 4) + ' m' +
    (s ? '\nslot d ' + fmt(s[0], 3) + ' m, alpha ' + fmt(s[1], 4) + ' rad' : '') +
    (p ? '\nslot at (' + fmt(p[0], 3) + ', ' + fmt(p[1], 3) + ')' : '');
  const r = world.getBoundingClientRect();
  tip.style.left = (r.left + hover[0] + 14) + 'px'; tip.style.top = (r.top + hover[1] + 10) + 'px';
  tip.hidden = false;
}
world.addEventListener('mousemove', e => {
  const r = world.getBoundingClientRect();
  hover = [e.clientX - r.left, e.clientY - r.top];
  requestDraw();
});
world.addEventListener('mouseleave', () => { hover = null; requestDraw(); });

function updateFacts() {
  const f = S.frame, init = S.init, rows = [];
  const add = (k, v) => rows.push('<tr><td>' + k + '</td><td>' + v + '</td></tr>');
  add('mode', init ? init.mode + (init.mode === 'live' ? (S.ended ? ' (run finished)' : S.connected ? '' : ' (disconnected)') : '') + ', ' + init.model + (init.mode === 'live' ? ', ' + (init.lockstep ? 'lockstep' : 'realtime') : '') : '-');
  if (f) {
    add('run time', fmt(f.t, 2) + ' s of ' + fmt(init ? init.duration : null, 1) + ' (tick ' + f.tick + ')');
    if (f.wall !== null) add('wall time', fmt(f.wall, 1) + ' s');
    add('formation', esc(f.formation || '-') + ' (epoch ' + f.epoch + ')');
    if (f.leader) {
      add('guide', 'speed ' + fmt(f.leader[6], 3) + ' m/s, turn ' + fmt(f.leader[7], 4) + ' rad/s');
      add('frame B', '&Theta;<sub>B</sub> ' + fmt(f.leader[4], 3) + ' rad, &psi; ' + fmt(f.leader[5], 3) + ' rad');
    }
    let alive = 0, heard = 0, seen = 0, worst = 0; const lost = [];
    f.agents.forEach((a, i) => { if (!a) return; heard++; if (a[4] & 1) alive++; else lost.push(i + 1); if (a[4] & 2) seen++; if (a[3] !== null) worst = Math.max(worst, a[3]); });
    add('agents', '<span class="ok">' + alive + ' alive</span>' + (lost.length ? ', <span class="lost">' + lost.length + ' lost: ' + lost.slice(0, 20).join(' ') + (lost.length > 20 ? ' ...' : '') + '</span>' : '') + ' of ' + f.agents.length + (heard < f.agents.length ? ' (' + (f.agents.length - heard) + ' not heard)' : ''));
    add('max pos_err', fmt(worst, 4) + ' m');
    if (init && init.sensor) add('target seen by', seen + ' agent' + (seen === 1 ? '' : 's'));
    if (init && init.mode === 'live') add('feed', fmt(S.fps, 1) + ' frames/s, ' + (S.lastBytes / 1024).toFixed(1) + ' KiB/frame');
  }
  document.getElementById('facts').innerHTML = rows.join('');
}

function drawSparklines() {
  sparkDirty = false;
  const f = S.frame; if (!f) return;
  const n = f.agents.length, rowH = 16, labelW = 34, valueW = 62;
  const w = spark.parentElement.clientWidth - 2, dpr = window.devicePixelRatio || 1;
  spark.style.width = w + 'px'; spark.style.height = n * rowH + 'px';
  spark.width = Math.round(w * dpr); spark.height = Math.round(n * rowH * dpr);
  sctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  sctx.fillStyle = '#10141a'; sctx.fillRect(0, 0, w, n * rowH);
  let end = S.hist.length;
  while (end > 0 && S.hist[end - 1][1] > f.t + 1e-9) end--;
  const start = Math.max(0, end - SPARK_ROWS);
  document.getElementById('histspan').textContent = end > start ? fmt(S.hist[end - 1][1] - S.hist[start][1], 1) + ' s' : '-';
  const lo = -4, hi = 2;  // log10 pos_err from 0.1 mm to 100 m
  const plotW = w - labelW - valueW;
  sctx.font = '11px sans-serif';
  for (let i = 0; i < n; i++) {
    const y0 = i * rowH, a = f.agents[i];
    sctx.fillStyle = a && (a[4] & 1) ? '#8895a7' : '#ff6b6b';
    sctx.fillText(String(i + 1), 4, y0 + 12);
    sctx.strokeStyle = colour(i, 0.9); sctx.lineWidth = 1; sctx.beginPath();
    let open = false;
    for (let r = start; r < end; r++) {
      const e = S.hist[r][4 + 3 * i];
      if (e === null) { open = false; continue; }
      const v = Math.min(hi, Math.max(lo, Math.log10(Math.max(e, 1e-12))));
      const x = labelW + (end - start > 1 ? (r - start) / (SPARK_ROWS - 1) : 0) * plotW;
      const y = y0 + rowH - 2 - (v - lo) / (hi - lo) * (rowH - 4);
      if (open) sctx.lineTo(x, y); else { sctx.moveTo(x, y); open = true; }
    }
    sctx.stroke();
    sctx.fillStyle = '#d8dee9';
    sctx.fillText(a ? fmt(a[3], 4) : '-', labelW + plotW + 4, y0 + 12);
  }
}

// ---- live: server-sent events
function live() {
  const es = new EventSource('/events');
  es.addEventListener('open', () => { S.connected = true; requestDraw(); });
  es.addEventListener('init', e => onInit(JSON.parse(e.data)));
  es.addEventListener('frame', e => onFrame(JSON.parse(e.data), e.data.length));
  // The run is over: close, or the browser would retry a server that is about to go.
  es.addEventListener('end', () => { S.ended = true; es.close(); requestDraw(); });
  es.addEventListener('error', () => { S.connected = false; requestDraw(); });
}

// ---- replay: frames by index, played at the chosen speed
async function replay() {
  const init = await (await fetch('/api/replay/init')).json();
  onInit(init);
  S.connected = true;
  const seek = document.getElementById('seek'), play = document.getElementById('play'), speed = document.getElementById('speed');
  document.getElementById('replay').hidden = false;
  seek.max = String(Math.max(0, init.frames - 1));
  const span = init.frames > 1 ? (init.t_last - init.t_first) / (init.frames - 1) : 1;
  const show = async i => {
    S.replay.busy = true;
    try {
      const text = await (await fetch('/api/replay/frame?i=' + i)).text();
      S.replay.index = i; seek.value = String(i); sparkDirty = true;
      onFrame(JSON.parse(text), text.length);
    } finally { S.replay.busy = false; }
  };
  play.addEventListener('click', () => { S.replay.playing = !S.replay.playing; play.textContent = S.replay.playing ? 'pause' : 'play'; });
  seek.addEventListener('input', () => { S.replay.pos = Number(seek.value); show(S.replay.pos); });
  document.addEventListener('keydown', e => { if (e.key === ' ') { e.preventDefault(); play.click(); } });
  await show(0);
  let last = performance.now();
  setInterval(() => {
    const now = performance.now(), dt = (now - last) / 1000; last = now;
    if (!S.replay.playing || S.replay.busy) return;
    if (S.replay.index >= init.frames - 1) { S.replay.playing = false; play.textContent = 'play'; return; }
    S.replay.pos = Math.min(init.frames - 1, S.replay.pos + dt * Number(speed.value) / span);
    const i = Math.floor(S.replay.pos);
    if (i !== S.replay.index) show(i);
  }, 50);
  play.addEventListener('click', () => { if (S.replay.playing && S.replay.index >= init.frames - 1) { S.replay.pos = 0; show(0); } });
}

// ---- pan and zoom
world.addEventListener('wheel', e => {
  e.preventDefault(); V.auto = false;
  const k = Math.exp(-e.deltaY * 0.0015), r = world.getBoundingClientRect();
  const mx = e.clientX - r.left - r.width / 2, my = e.clientY - r.top - r.height / 2;
  V.cx += mx / V.scale * (1 - 1 / k); V.cy -= my / V.scale * (1 - 1 / k); V.scale *= k;
  requestDraw();
}, {passive: false});
world.addEventListener('mousedown', e => { V.drag = [e.clientX, e.clientY]; });
window.addEventListener('mouseup', () => { V.drag = null; });
window.addEventListener('mousemove', e => {
  if (!V.drag) return;
  V.auto = false; V.cx -= (e.clientX - V.drag[0]) / V.scale; V.cy += (e.clientY - V.drag[1]) / V.scale;
  V.drag = [e.clientX, e.clientY]; requestDraw();
});
world.addEventListener('dblclick', () => { V.auto = true; requestDraw(); });
window.addEventListener('resize', () => { sparkDirty = true; requestDraw(); });
setInterval(() => { if (sparkDirty) drawSparklines(); }, 250);

window.swarmView = {
  state() {
    const f = S.frame;
    if (!f) return {mode: S.init ? S.init.mode : null, frames: S.frames, agents: []};
    const agents = [];
    f.agents.forEach((a, i) => { if (a) agents.push({id: i + 1, x: a[0], y: a[1], theta: a[2], pos_err: a[3], alive: (a[4] & 1) !== 0}); });
    return {mode: S.init ? S.init.mode : null, t: f.t, tick: f.tick, epoch: f.epoch, formation: f.formation,
            frames: S.frames, bytes: S.bytes, ended: S.ended, agents};
  },
  /// Where agent `id` is drawn, in CSS pixels of the page (for pointer tests).
  screen(id) {
    const a = S.frame && S.frame.agents[id - 1];
    if (!a) return null;
    const r = world.getBoundingClientRect();
    return [r.left + sx(a[0], world.clientWidth), r.top + sy(a[1], world.clientHeight)];
  },
};

fetch('/api/mode').then(r => r.json()).then(m => { if (m.mode === 'replay') replay(); else live(); });
requestDraw();
})();
</script></body></html>
)PAGE";

}  // namespace

std::string_view ViewPageHtml() { return kPage; }

}  // namespace swarm::view
