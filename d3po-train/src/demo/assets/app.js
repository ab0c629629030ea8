// D3PO live demo page. Plain canvas drawing (no chart library): four small
// charts need ~200 lines, and nothing has to be vendored or loaded from a CDN.
// All state that matters (ω, controls) lives on the server; this page shows
// it and sends requests. window.__demo exposes what the browser test reads.
'use strict';

const COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
  '#e377c2', '#7f7f7f', '#bcbd22', '#17becf', '#393b79', '#637939', '#8c6d31',
  '#843c39', '#7b4173', '#3182bd'];
const SPEEDS = [1, 2, 5, 10, 20, 50, 100, 200, 500];
const MAX_FRAMES = 5000;

const demo = { meta: null, state: null, frames: [], episode: [], telemetry: 0, errors: [] };
window.__demo = demo;
const $ = (id) => document.getElementById(id);
// The run's token comes in this page's own URL (`d3po-train demo` prints
// http://…/?token=…); every API call carries it, as a header on fetch and as
// a query parameter on EventSource, which cannot set headers. Why a header
// and not a cookie: d3po-train/src/demo/server/guard.rs.
const TOKEN = new URLSearchParams(location.search).get('token') || '';
function api(path, options = {}) {
  return fetch(path, { ...options, headers: { ...(options.headers || {}), 'x-d3po-token': TOKEN } });
}
function postJson(path, body) {
  return api(path, { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
}
let dirty = false;
let dragging = -1;

function fmt(x, d = 3) { return (x === null || x === undefined) ? '–' : Number(x).toFixed(d); }

// ---------- canvas helpers ----------
function ctx2d(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
  }
  const c = canvas.getContext('2d');
  c.setTransform(dpr, 0, 0, dpr, 0, 0);
  c.clearRect(0, 0, w, h);
  c.font = '11px system-ui, sans-serif';
  return { c, w, h };
}

function niceRange(lo, hi) {
  if (!isFinite(lo) || !isFinite(hi)) return [0, 1];
  if (lo === hi) { lo -= 1; hi += 1; }
  const pad = (hi - lo) * 0.05;
  return [lo - pad, hi + pad];
}

function axes(c, x0, y0, w, h, lo, hi) {
  c.strokeStyle = '#d7dde3'; c.fillStyle = '#5c6670'; c.lineWidth = 1;
  c.textAlign = 'right'; c.textBaseline = 'middle';
  for (let i = 0; i <= 4; i++) {
    const v = lo + (hi - lo) * i / 4, y = y0 + h - h * i / 4;
    c.beginPath(); c.moveTo(x0, y); c.lineTo(x0 + w, y); c.stroke();
    c.fillText(Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2), x0 - 4, y);
  }
}

// Bars centred on zero (values may be negative); labels under each bar.
function barChart(canvas, values, labels, colors, fixed) {
  const { c, w, h } = ctx2d(canvas);
  if (!values || values.length === 0) return;
  const left = 46, bottom = labels ? 34 : 8, top = 6;
  let lo = Math.min(0, ...values), hi = Math.max(0, ...values);
  if (fixed) { lo = Math.min(lo, fixed[0]); hi = Math.max(hi, fixed[1]); }
  [lo, hi] = niceRange(lo, hi);
  const ph = h - top - bottom, pw = w - left - 4;
  axes(c, left, top, pw, ph, lo, hi);
  const y = (v) => top + ph - (v - lo) / (hi - lo) * ph;
  const bw = pw / values.length;
  values.forEach((v, i) => {
    c.fillStyle = colors ? colors[i % colors.length] : (v >= 0 ? '#d62728' : '#1f77b4');
    const y0 = y(0), y1 = y(v);
    c.fillRect(left + i * bw + bw * 0.15, Math.min(y0, y1), bw * 0.7, Math.max(1, Math.abs(y1 - y0)));
  });
  if (labels) {
    c.fillStyle = '#5c6670'; c.textAlign = 'center'; c.textBaseline = 'top';
    const every = Math.ceil(values.length * 40 / pw);
    labels.forEach((l, i) => { if (i % every === 0) c.fillText(l, left + (i + 0.5) * bw, h - bottom + 4); });
  }
}

function lineChart(canvas, series, names) {
  const { c, w, h } = ctx2d(canvas);
  const n = series.length ? series[0].length : 0;
  const left = 46, bottom = 20, top = 6, legend = 16 * Math.ceil(names.length / 3);
  const ph = h - top - bottom - legend, pw = w - left - 4;
  let lo = Infinity, hi = -Infinity;
  series.forEach((s) => s.forEach((v) => { if (v < lo) lo = v; if (v > hi) hi = v; }));
  [lo, hi] = niceRange(lo, hi);
  axes(c, left, top, pw, ph, lo, hi);
  const xmax = Math.max(n - 1, (demo.meta && demo.meta.max_episode_steps || 2) - 1, 1);
  c.fillStyle = '#5c6670'; c.textAlign = 'center'; c.textBaseline = 'top';
  c.fillText('step', left + pw / 2, top + ph + 4);
  series.forEach((s, k) => {
    c.strokeStyle = COLORS[k % COLORS.length]; c.lineWidth = 1.3; c.beginPath();
    s.forEach((v, i) => {
      const x = left + pw * i / xmax, y = top + ph - (v - lo) / (hi - lo) * ph;
      if (i === 0) c.moveTo(x, y); else c.lineTo(x, y);
    });
    c.stroke();
  });
  c.textAlign = 'left'; c.textBaseline = 'middle';
  names.forEach((name, k) => {
    const x = left + (k % 3) * (pw / 3), y = h - legend + 8 + 16 * Math.floor(k / 3);
    c.fillStyle = COLORS[k % COLORS.length]; c.fillRect(x, y - 4, 10, 8);
    c.fillStyle = '#1d2329'; c.fillText(name, x + 14, y);
  });
}

// ---------- building-9d floor plan ----------
function tempColor(t, target) {
  const d = Math.max(-1, Math.min(1, (t - target) / 6));
  const mix = (a, b, f) => Math.round(a + (b - a) * f);
  return d < 0
    ? `rgb(${mix(255, 49, -d)},${mix(255, 130, -d)},${mix(255, 189, -d)})`
    : `rgb(${mix(255, 214, d)},${mix(255, 39, d)},${mix(255, 40, d)})`;
}

function layers(zones) {
  // Zones with the same floor height form a layer (one plan drawing).
  const byZ = new Map();
  zones.forEach((z, i) => {
    const key = z.z[0].toFixed(2);
    if (!byZ.has(key)) byZ.set(key, []);
    byZ.get(key).push(i);
  });
  return [...byZ.entries()].sort((a, b) => a[0] - b[0]).map((e) => e[1]);
}

function drawBuilding(frame) {
  const r = demo.meta.render, zones = r.zones;
  const { c, w, h } = ctx2d($('view'));
  const temps = frame.obs.slice(0, zones.length).map((x, i) => r.obs_low[i] + x * (r.obs_high[i] - r.obs_low[i]));
  const floorOf = (i) => r.floors.findIndex(([a, b]) => i >= a && i < b);
  const ls = layers(zones);
  // Three columns, one per reward floor; each column stacks its layers' plans.
  const cols = r.floors.length, colW = w / cols, legendH = 40;
  r.floors.forEach(([a, b], f) => {
    c.fillStyle = '#1d2329'; c.textAlign = 'left'; c.textBaseline = 'top';
    c.font = 'bold 12px system-ui, sans-serif';
    c.fillText(`floor ${f} (zones ${a}–${b - 1})`, f * colW + 4, 2);
    c.font = '11px system-ui, sans-serif';
    // Highest layer on top, like a section through the building.
    const mine = ls.filter((l) => floorOf(l[0]) === f).reverse();
    const slotH = (h - 18 - legendH) / Math.max(mine.length, 1);
    mine.forEach((layer, li) => {
      const xs = layer.flatMap((i) => zones[i].x), ys = layer.flatMap((i) => zones[i].y);
      const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
      const boxW = colW - 12, boxH = slotH - 22;
      const s = Math.min(boxW / (x1 - x0), boxH / (y1 - y0));
      const ox = f * colW + 6 + (boxW - s * (x1 - x0)) / 2, oy = 32 + li * slotH + (boxH - s * (y1 - y0)) / 2;
      const area = (i) => (zones[i].x[1] - zones[i].x[0]) * (zones[i].y[1] - zones[i].y[0]);
      const bySize = [...layer].sort((p, q) => area(q) - area(p));
      bySize.forEach((i) => {
        const z = zones[i];
        const rx = ox + (z.x[0] - x0) * s, ry = oy + (y1 - z.y[1]) * s;
        const rw = (z.x[1] - z.x[0]) * s, rh = (z.y[1] - z.y[0]) * s;
        c.fillStyle = tempColor(temps[i], r.target_c); c.fillRect(rx, ry, rw, rh);
        c.strokeStyle = '#5c6670'; c.lineWidth = 1; c.strokeRect(rx + .5, ry + .5, rw - 1, rh - 1);
        // HVAC action: a bar from the tile's centre, right = heating, left = cooling.
        const a = frame.action[i] || 0, cx = rx + rw / 2, by = ry + rh - 6;
        c.fillStyle = a >= 0 ? '#a50f15' : '#08519c';
        c.fillRect(a >= 0 ? cx : cx + a * rw * 0.4, by, Math.abs(a) * rw * 0.4, 3);
        if (rw > 26 && rh > 20) {
          c.fillStyle = '#1d2329'; c.textAlign = 'center'; c.textBaseline = 'middle';
          c.fillText(`${temps[i].toFixed(1)}°`, cx, ry + rh / 2 - 3);
        }
      });
      // Which layer this is: its largest zone's name (+ how many more).
      const name = zones[bySize[0]].name.toLowerCase().replace(/_/g, ' ');
      c.fillStyle = '#5c6670'; c.textAlign = 'left'; c.textBaseline = 'bottom';
      c.fillText(layer.length > 1 ? `${name} + ${layer.length - 1}` : name, ox, oy - 1);
    });
  });
  // Legend: colour scale and outdoor temperature.
  const ly = h - legendH + 8;
  for (let k = 0; k <= 120; k++) {
    c.fillStyle = tempColor(r.target_c - 6 + 12 * k / 120, r.target_c);
    c.fillRect(10 + k * 1.5, ly, 2, 10);
  }
  c.fillStyle = '#1d2329'; c.textAlign = 'left'; c.textBaseline = 'top';
  c.fillText(`${r.target_c - 6}°C`, 6, ly + 12);
  c.fillText(`${r.target_c}°C target`, 10 + 60 * 1.5 - 20, ly + 12);
  c.fillText(`${r.target_c + 6}°C`, 10 + 180 - 16, ly + 12);
  const n = zones.length, ext = (k) => r.obs_low[n + k] + frame.obs[n + k] * (r.obs_high[n + k] - r.obs_low[n + k]);
  c.fillText(`outdoor ${ext(0).toFixed(1)}°C · ground ${ext(2).toFixed(1)}°C · bar = HVAC (→ heat, ← cool)`, 210, ly);
}

function drawState(frame) {
  const labels = frame.obs.map((_, i) => `s${i}`);
  barChart($('view'), frame.obs, labels, null);
}

// ---------- page ----------
function buildPage(meta) {
  $('env').textContent = `${meta.env_id} · ${meta.model}`;
  const note = $('render-note');
  if (meta.render.kind !== 'building') { note.hidden = false; note.textContent = meta.render.note; }
  $('action-title').textContent = meta.render.kind === 'building'
    ? `HVAC actions (23 zones, fraction of ${meta.render.hvac_kw} kW; + heats)` : 'Action';
  const sliders = $('sliders');
  meta.objectives.forEach((name, i) => {
    const row = document.createElement('div');
    row.className = 'slider';
    row.innerHTML = `<label for="w${i}"><span class="swatch" style="background:${COLORS[i % COLORS.length]}"></span>${name}</label>` +
      `<input type="range" id="w${i}" min="0" max="1000" step="1" value="0" data-index="${i}">` +
      `<output id="wv${i}">–</output>`;
    sliders.appendChild(row);
    const input = row.querySelector('input');
    input.addEventListener('input', () => { dragging = i; sendSlider(i, input.value / 1000); });
    input.addEventListener('change', () => { dragging = -1; sendSlider(i, input.value / 1000); });
  });
  const tbody = $('returns').querySelector('tbody');
  meta.objectives.forEach((name, i) => {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td><span class="swatch" style="background:${COLORS[i % COLORS.length]}"></span>${name}</td><td id="r${i}">–</td><td id="g${i}">–</td>`;
    tbody.appendChild(tr);
  });
  const speed = $('speed');
  SPEEDS.forEach((s) => { const o = document.createElement('option'); o.value = s; o.textContent = s; speed.appendChild(o); });
  speed.addEventListener('change', () => control({ steps_per_second: Number(speed.value) }));
  $('pause').addEventListener('click', () => control({ action: demo.state && demo.state.paused ? 'resume' : 'pause' }));
  $('reset').addEventListener('click', () => control({ action: 'reset' }));
  const svc = $('services');
  Object.entries(meta.services).forEach(([k, v]) => { const li = document.createElement('li'); li.textContent = `${k}: ${v}`; svc.appendChild(li); });
}

// One slider request in flight; while it runs, only the newest move waits.
let inflight = false, pending = null;
async function sendSlider(index, value) {
  pending = { index, value };
  if (inflight) return;
  inflight = true;
  while (pending) {
    const body = pending; pending = null;
    try {
      const r = await postJson('/api/pref', body);
      if (r.status === 403) { $('pref-error').textContent = await r.text(); continue; }
      const j = await r.json();
      $('pref-error').textContent = r.ok ? '' : j.error;
      if (r.ok) showPref(j.pref, j.seq);
    } catch (e) { $('pref-error').textContent = String(e); }
  }
  inflight = false;
}

async function control(body) {
  const r = await postJson('/api/control', body);
  if (r.ok) showState(await r.json());
}

function showPref(pref, seq) {
  pref.forEach((w, i) => {
    const input = $(`w${i}`);
    if (dragging !== i) input.value = Math.round(w * 1000);
    $(`wv${i}`).textContent = w.toFixed(3);
  });
  $('seq').textContent = seq;
}

function showState(s) {
  demo.state = s;
  showPref(s.pref, s.seq);
  $('pause').textContent = s.paused ? 'Resume' : 'Pause';
  $('speed').value = String(SPEEDS.reduce((a, b) => Math.abs(b - s.steps_per_second) < Math.abs(a - s.steps_per_second) ? b : a));
  $('policy').textContent = s.policy.pid ? `pid ${s.policy.pid} (start ${s.policy.starts})` : 'restarting…';
  $('latency').textContent = s.latency_ms === null ? '–' : `${s.latency_ms.toFixed(1)} ms (seq ${s.seq} published → first step using it)`;
}

function onFrame(f) {
  demo.telemetry += 1;
  demo.frames.push(f);
  if (demo.frames.length > MAX_FRAMES) demo.frames.splice(0, demo.frames.length - MAX_FRAMES);
  const last = demo.episode[demo.episode.length - 1];
  if (!last || f.step <= last.step || f.pid !== last.pid) demo.episode = [];
  demo.episode.push(f);
  dirty = true;
}

function render() {
  requestAnimationFrame(render);
  if (!dirty || !demo.meta) return;
  dirty = false;
  const f = demo.episode[demo.episode.length - 1];
  if (!f) return;
  $('episode').textContent = `${f.episode} (seed ${f.episode_seed})`;
  $('step').textContent = f.step;
  $('applied-seq').textContent = f.pref_seq;
  $('applied-pref').textContent = `[${f.pref.map((x) => x.toFixed(2)).join(', ')}]`;
  const m = demo.meta;
  if (m.render.kind === 'building') drawBuilding(f); else drawState(f);
  const aLabels = f.action.map((_, i) => String(i));
  barChart($('actions'), f.action, aLabels, null, m.action_kind === 'box' ? [-1, 1] : null);
  const series = m.objectives.map((_, k) => demo.episode.map((e) => e.reward[k]));
  lineChart($('reward-lines'), series, m.objectives);
  barChart($('reward-bars'), f.reward, m.objectives.map((n) => n.replace(/_/g, ' ')), COLORS);
  f.reward.forEach((r, i) => { $(`r${i}`).textContent = fmt(r); $(`g${i}`).textContent = fmt(f.return[i], 2); });
}

async function main() {
  const r = await api('/api/meta');
  // 403: opened without the token (or from another address); the reason says which.
  if (!r.ok) throw new Error((await r.text()).trim());
  const meta = await r.json();
  demo.meta = meta;
  buildPage(meta);
  const es = new EventSource(`/api/events?token=${encodeURIComponent(TOKEN)}`);
  es.addEventListener('open', () => { $('conn').textContent = 'live'; });
  es.addEventListener('error', () => { $('conn').textContent = 'reconnecting…'; });
  es.addEventListener('state', (e) => showState(JSON.parse(e.data)));
  es.addEventListener('tel', (e) => onFrame(JSON.parse(e.data)));
  window.addEventListener('resize', () => { dirty = true; });
  requestAnimationFrame(render);
}
main().catch((e) => { demo.errors.push(String(e)); $('conn').textContent = `error: ${e}`; });
