// Speak U2 editor page: one take at a time from the server's queue; timeline (ruler, waveform,
// spectrogram, word and phone tiers), playback, the 3D head, edits with undo, recovery, Save.
import { PeakPyramid, sampleColumns, SpectrogramTiles } from './wave.js';

const $ = (id) => document.getElementById(id);
const api = (path) => `api/${path}`;
const MIN_WORD = 0.01, MIN_PHONE = 0.005, SNAP_PX = 8, EDGE_PX = 5, SAME_EDGE = 0.002;
const ROW = { ruler: 24, words: 46, phones: 30, gap: 1 };

const E = {
  queue: [], takeId: 0, take: null,
  edit: null,          // {words: [{start, end, dominance, emotion, lock}], phones: [{start, end}]}
  base: null,          // the server's words/phones, as loaded or last saved
  undo: [], redo: [], savedSnapshot: '',
  view: { start: 0, spp: 0.01 }, playhead: 0, selected: -1, range: null,
  pyramid: null, spec: null, audio: null, ctx: null, source: null, playing: null,
  keys: {}, strategy: 'natural', head: null, drag: null, snapHint: null, dirty: false,
  ready: false, waveformDrawnAt: 0, recoveryTimer: 0, recoveryWrite: null, frameTimes: [],
};
window.__editor = E;

// ---------------------------------------------------------------- helpers
function fmtTime(s) {
  const m = Math.floor(s / 60), r = s - 60 * m;
  return `${m}:${r.toFixed(3).padStart(6, '0')}`;
}
function status(text, cls = '') { const el = $('statusText'); el.textContent = text; el.className = cls; }
async function getJson(path) {
  const r = await fetch(path);
  const body = await r.json();
  if (!r.ok) throw new Error(body.error || `${r.status} ${path}`);
  return body;
}
async function getBytes(path) {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${r.status} ${path}`);
  return r.arrayBuffer();
}
const snapshot = () => JSON.stringify(E.edit);

// ---------------------------------------------------------------- layout
const canvas = $('timeline'), ov = $('overview');
let W = 0, H = 0, dpr = 1, rows = {};
function layout() {
  dpr = window.devicePixelRatio || 1;
  W = canvas.clientWidth; H = canvas.clientHeight;
  canvas.width = Math.round(W * dpr); canvas.height = Math.round(H * dpr);
  ov.width = Math.round(ov.clientWidth * dpr); ov.height = Math.round(ov.clientHeight * dpr);
  const free = Math.max(120, H - ROW.ruler - ROW.words - ROW.phones - 4 * ROW.gap);
  const wave = Math.round(free * 0.56), spec = free - wave;
  let y = 0;
  rows = {};
  for (const [name, h] of [['ruler', ROW.ruler], ['wave', wave], ['spec', spec], ['words', ROW.words], ['phones', ROW.phones]]) {
    rows[name] = { y, h }; y += h + ROW.gap;
  }
  E.rows = rows;
  clampView();
  redraw();
}
new ResizeObserver(layout).observe(canvas);

const tx = (t) => (t - E.view.start) / E.view.spp;            // seconds -> css px
const xt = (x) => E.view.start + x * E.view.spp;              // css px -> seconds
function duration() { return E.take ? E.take.audioSec : 1; }
function clampView() {
  const d = duration();
  E.view.spp = Math.min(Math.max(E.view.spp, 0.00005), d / Math.max(1, W) * 1.02);
  E.view.start = Math.min(Math.max(0, E.view.start), Math.max(0, d - W * E.view.spp));
}
function zoom(factor, atX = W / 2) {
  const t = xt(atX);
  E.view.spp *= factor;
  clampView();
  E.view.start = t - atX * E.view.spp;
  clampView();
  redraw();
}
function fit() { E.view.start = 0; E.view.spp = duration() / Math.max(1, W); clampView(); redraw(); }
function reveal(t0, t1) {
  const a = tx(t0), b = tx(t1);
  if (a < 20 || b > W - 20) { E.view.start = (t0 + t1) / 2 - W * E.view.spp / 2; clampView(); }
}

// ---------------------------------------------------------------- drawing
let drawQueued = false;
function redraw() { if (!drawQueued) { drawQueued = true; requestAnimationFrame(draw); } }

// The ruler, waveform and spectrogram change only with the view: they are drawn into a layer
// of their own once per view, so a frame of a drag redraws only the tiers and the overlay.
const layer = document.createElement('canvas');
let layerKey = '';
function drawLayer() {
  const key = [E.view.start, E.view.spp, W, H, dpr, !!E.pyramid, !!E.spec, !!E.audio].join('|');
  if (key === layerKey) return;
  layerKey = key;
  layer.width = canvas.width; layer.height = canvas.height;
  const g = layer.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#101216'; g.fillRect(0, 0, W, H);
  drawRuler(g); drawWave(g); drawSpec(g);
}

function draw() {
  drawQueued = false;
  const t0 = performance.now();
  const g = canvas.getContext('2d');
  if (!E.take) { g.setTransform(dpr, 0, 0, dpr, 0, 0); g.fillStyle = '#101216'; g.fillRect(0, 0, W, H); return; }
  drawLayer();
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.drawImage(layer, 0, 0);
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  if (E.selected >= 0) {
    const w = E.edit.words[E.selected];
    g.fillStyle = 'rgba(79,157,255,0.10)'; g.fillRect(tx(w.start), rows.wave.y, tx(w.end) - tx(w.start), rows.wave.h);
  }
  drawWords(g); drawPhones(g);
  // selection range, snap hint and playhead across the rows
  if (E.range) {
    const a = tx(Math.min(E.range[0], E.range[1])), b = tx(Math.max(E.range[0], E.range[1]));
    g.fillStyle = 'rgba(79,157,255,0.16)'; g.fillRect(a, rows.wave.y, b - a, H - rows.wave.y);
  }
  if (E.snapHint !== null) {
    const x = Math.round(tx(E.snapHint)) + 0.5;
    g.strokeStyle = '#53c98b'; g.setLineDash([4, 3]); g.beginPath(); g.moveTo(x, rows.wave.y); g.lineTo(x, H); g.stroke(); g.setLineDash([]);
  }
  const px = Math.round(tx(E.playhead)) + 0.5;
  if (px >= 0 && px <= W) {
    g.strokeStyle = '#ffdf5e'; g.lineWidth = 1; g.beginPath(); g.moveTo(px, 0); g.lineTo(px, H); g.stroke();
    g.fillStyle = '#ffdf5e'; g.beginPath(); g.moveTo(px - 6, 0); g.lineTo(px + 6, 0); g.lineTo(px, 9); g.fill();
  }
  drawOverview();
  if (E.pyramid && !E.waveformDrawnAt) {
    E.waveformDrawnAt = performance.now();
    performance.mark('speaku2-waveform-drawn');
    document.body.dataset.waveform = 'drawn';
  }
  E.frameTimes.push(performance.now() - t0);
  if (E.frameTimes.length > 600) E.frameTimes.shift();
}

function niceStep(secPerPx) {
  const want = secPerPx * 90;
  for (const s of [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600]) if (s >= want) return s;
  return 1200;
}

function drawRuler(g) {
  const { y, h } = rows.ruler;
  g.fillStyle = '#1b1e25'; g.fillRect(0, y, W, h);
  const step = niceStep(E.view.spp), t1 = xt(W);
  g.strokeStyle = '#3a4150'; g.fillStyle = '#8a93a5'; g.font = '11px ui-monospace, monospace'; g.textBaseline = 'top';
  for (let t = Math.ceil(E.view.start / step) * step; t <= t1; t += step) {
    const x = Math.round(tx(t)) + 0.5;
    g.beginPath(); g.moveTo(x, y + h - 8); g.lineTo(x, y + h); g.stroke();
    const label = step < 1 ? fmtTime(t).replace(/0+$/, '').replace(/\.$/, '') : fmtTime(t).slice(0, -4);
    g.fillText(label, x + 3, y + 5);
    const sub = step / 5;
    for (let k = 1; k < 5; k++) { const xs = Math.round(tx(t + k * sub)) + 0.5; g.beginPath(); g.moveTo(xs, y + h - 4); g.lineTo(xs, y + h); g.stroke(); }
  }
  // frame grid hint at deep zoom: one tick per animation frame
  const fps = E.take.fps;
  if (1 / fps / E.view.spp > 6) {
    g.strokeStyle = '#2b3140';
    for (let f = Math.ceil(E.view.start * fps); f / fps <= t1; f++) { const x = Math.round(tx(f / fps)) + 0.5; g.beginPath(); g.moveTo(x, y); g.lineTo(x, y + 4); g.stroke(); }
  }
}

function drawWave(g) {
  const { y, h } = rows.wave, mid = y + h / 2;
  g.fillStyle = '#12151a'; g.fillRect(0, y, W, h);
  g.strokeStyle = '#222733'; g.beginPath(); g.moveTo(0, mid + 0.5); g.lineTo(W, mid + 0.5); g.stroke();
  if (!E.pyramid) return;
  const cols = Math.ceil(W);
  const useSamples = E.audio && E.view.spp < E.pyramid.binSec;
  const mm = useSamples ? sampleColumns(E.audio.getChannelData(0), E.audio.sampleRate, E.view.start, E.view.spp, cols)
                        : E.pyramid.columns(E.view.start, E.view.spp, cols);
  const amp = h * 0.46;
  g.fillStyle = '#4f9dff';
  for (let x = 0; x < cols; x++) {
    const lo = mm[2 * x], hi = mm[2 * x + 1];
    const top = mid - hi * amp, bottom = mid - lo * amp;
    g.fillRect(x, top, 1, Math.max(1, bottom - top));
  }
  // onsets: snapping hints
  g.fillStyle = 'rgba(83,201,139,0.75)';
  for (const t of E.take.onsets) {
    const x = tx(t);
    if (x < -2 || x > W + 2) continue;
    g.fillRect(Math.round(x) - 0.5, y + h - 7, 1.5, 7);
  }
  g.fillStyle = '#8a93a5'; g.font = '10px system-ui'; g.textBaseline = 'top';
  g.fillText('WAVEFORM', 6, y + 4);
}

function drawSpec(g) {
  const { y, h } = rows.spec;
  g.fillStyle = '#08090e'; g.fillRect(0, y, W, h);
  if (E.spec) E.spec.draw(g, E.view.start, E.view.spp, 0, y, W, h, E.spec.bins);
  g.fillStyle = 'rgba(220,225,235,0.7)'; g.font = '10px system-ui'; g.textBaseline = 'top';
  g.fillText('SPECTROGRAM 0–8 kHz', 6, y + 4);
}

function wordColours(i) {
  const tw = E.take.words[i], sel = i === E.selected;
  if (tw.issue === 'mismatch') return { fill: sel ? '#6b2b33' : '#4a2128', edge: '#ff5d5d' };
  if (tw.issue === 'low-confidence') return { fill: sel ? '#5d4a22' : '#3f3519', edge: '#ffb547' };
  return { fill: sel ? '#2f4b74' : '#262d3a', edge: sel ? '#6fb1ff' : '#3f4a5e' };
}

function drawWords(g) {
  const { y, h } = rows.words;
  g.fillStyle = '#161920'; g.fillRect(0, y, W, h);
  g.font = '600 13px system-ui'; g.textBaseline = 'middle';
  const t0 = E.view.start, t1 = xt(W);
  E.edit.words.forEach((w, i) => {
    if (w.end < t0 || w.start > t1) return;
    const a = tx(w.start), b = tx(w.end), c = wordColours(i);
    g.fillStyle = c.fill; g.fillRect(a, y + 3, Math.max(1, b - a), h - 6);
    if (b - a < 4) { g.fillStyle = c.edge; g.fillRect(a, y + 3, 1, h - 6); return; }  // a whole long take: no detail
    g.strokeStyle = c.edge; g.lineWidth = 1; g.strokeRect(Math.round(a) + 0.5, y + 3.5, Math.max(1, Math.round(b - a) - 1), h - 7);
    if (w.lock) { g.fillStyle = '#8fb8ff'; g.fillRect(a, y + 3, Math.max(1, b - a), 3); }
    if (b - a > 18) {
      g.save(); g.beginPath(); g.rect(a + 2, y, b - a - 4, h); g.clip();
      let textX = a + 5;
      if (w.lock && b - a > 34) { drawLock(g, a + 5, y + h / 2 - 10); textX += 13; }
      g.fillStyle = '#e8ecf3';
      g.fillText(E.take.words[i].text, textX, y + h / 2 - 4);
      g.fillStyle = '#8a93a5'; g.font = '10px system-ui';
      const sub = w.emotion ? w.emotion : (E.take.words[i].issue !== 'ok' ? E.take.words[i].issue : '');
      if (sub) g.fillText(sub, a + 5, y + h / 2 + 11);
      g.font = '600 13px system-ui';
      g.restore();
    }
  });
  g.fillStyle = '#8a93a5'; g.font = '10px system-ui'; g.textBaseline = 'top';
}

/** A padlock, 9 x 11 px, its top left at (x, y). */
function drawLock(g, x, y) {
  g.strokeStyle = '#8fb8ff'; g.fillStyle = '#8fb8ff'; g.lineWidth = 1.5;
  g.beginPath(); g.arc(x + 4.5, y + 4.5, 3, Math.PI, 0); g.stroke();
  g.fillRect(x, y + 4.5, 9, 6.5);
  g.lineWidth = 1;
}

function drawPhones(g) {
  const { y, h } = rows.phones;
  g.fillStyle = '#14161c'; g.fillRect(0, y, W, h);
  g.font = '11px ui-monospace, monospace'; g.textBaseline = 'middle';
  const t0 = E.view.start, t1 = xt(W);
  E.edit.phones.forEach((p, i) => {
    if (p.end < t0 || p.start > t1) return;
    const a = tx(p.start), b = tx(p.end);
    const inSel = E.take.phones[i].word === E.selected;
    g.fillStyle = inSel ? '#283a55' : '#1f232c'; g.fillRect(a, y + 3, Math.max(1, b - a), h - 6);
    if (b - a < 4) return;
    g.strokeStyle = '#394254'; g.strokeRect(Math.round(a) + 0.5, y + 3.5, Math.max(1, Math.round(b - a) - 1), h - 7);
    if (b - a > 14) { g.fillStyle = '#b9c2d3'; g.fillText(E.take.phones[i].phone, a + 3, y + h / 2); }
  });
}

function drawOverview() {
  const g = ov.getContext('2d'), w = ov.clientWidth, h = ov.clientHeight;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#0c0e12'; g.fillRect(0, 0, w, h);
  const d = duration();
  if (E.pyramid) {
    const mm = E.pyramid.columns(0, d / w, Math.ceil(w));
    g.fillStyle = '#33507a';
    for (let x = 0; x < w; x++) { const top = h / 2 - mm[2 * x + 1] * h * 0.45, bot = h / 2 - mm[2 * x] * h * 0.45; g.fillRect(x, top, 1, Math.max(1, bot - top)); }
  }
  if (E.take) {
    for (const tw of E.take.words) {
      if (tw.issue === 'ok') continue;
      g.fillStyle = tw.issue === 'mismatch' ? '#ff5d5d' : '#ffb547';
      g.fillRect(tw.start / d * w, h - 4, Math.max(2, (tw.end - tw.start) / d * w), 4);
    }
  }
  const a = E.view.start / d * w, b = (E.view.start + W * E.view.spp) / d * w;
  g.strokeStyle = '#6fb1ff'; g.fillStyle = 'rgba(111,177,255,0.12)';
  g.fillRect(a, 0, b - a, h); g.strokeRect(a + 0.5, 0.5, Math.max(2, b - a - 1), h - 1);
  const p = E.playhead / d * w; g.fillStyle = '#ffdf5e'; g.fillRect(p, 0, 1, h);
}

// ---------------------------------------------------------------- audio
function audioCtx() {
  if (!E.ctx) E.ctx = new AudioContext();
  if (E.ctx.state === 'suspended') E.ctx.resume();
  return E.ctx;
}
function stop() {
  if (E.source) { try { E.source.stop(); } catch (_) { /* already ended */ } E.source = null; }
  E.playing = null;
  $('play').innerHTML = '&#9654; Play';
}
function play(from, to) {
  if (!E.audio) { status('The audio is still loading…'); return; }
  stop();
  const ctx = audioCtx(), src = ctx.createBufferSource();
  src.buffer = E.audio; src.connect(ctx.destination);
  const end = Math.min(to ?? duration(), duration());
  src.start(0, from, Math.max(0, end - from));
  E.source = src;
  E.playing = { from, to: end, at: ctx.currentTime };
  src.onended = () => { if (E.source === src) { stop(); redraw(); } };
  $('play').innerHTML = '&#10074;&#10074; Pause';
  requestAnimationFrame(tick);
}
function tick() {
  if (!E.playing) return;
  E.playhead = Math.min(E.playing.to, E.playing.from + (E.ctx.currentTime - E.playing.at));
  const x = tx(E.playhead);
  if (x > W - 40 || x < 0) { E.view.start = E.playhead - W * E.view.spp * 0.1; clampView(); }
  updateHead(); updateClock(); redraw();
  requestAnimationFrame(tick);
}
function scrubGrain(t) {
  if (!E.audio) return;
  const ctx = audioCtx(), src = ctx.createBufferSource(), gain = ctx.createGain();
  src.buffer = E.audio; src.connect(gain); gain.connect(ctx.destination);
  const len = 0.06;
  gain.gain.setValueAtTime(1, ctx.currentTime); gain.gain.linearRampToValueAtTime(0, ctx.currentTime + len);
  src.start(0, Math.max(0, Math.min(t, duration() - len)), len);
}
function togglePlay() { if (E.playing) stop(); else play(E.playhead >= duration() - 0.01 ? 0 : E.playhead); }
function playSelection() {
  if (E.range) { const [a, b] = [Math.min(...E.range), Math.max(...E.range)]; play(a, b); return; }
  if (E.selected >= 0) { const w = E.edit.words[E.selected]; play(w.start, w.end); }
}

// ---------------------------------------------------------------- head
function updateHead() { if (E.head) E.head.setTime(E.playhead); }
function updateClock() { $('clock').textContent = fmtTime(E.playhead); }
async function loadKeys(strategy) {
  if (!E.keys[strategy]) E.keys[strategy] = await getJson(api(`take/${E.takeId}/keys?strategy=${strategy}`));
  E.strategy = strategy;
  for (const b of document.querySelectorAll('#strategy button')) b.classList.toggle('on', b.dataset.strategy === strategy);
  if (E.head) E.head.setKeys(E.keys[strategy]);
}

// ---------------------------------------------------------------- edits
function isMoved(i) {
  const w = E.edit.words[i], b = E.base.words[i];
  return Math.abs(w.start - b.start) > 0.0005 || Math.abs(w.end - b.end) > 0.0005;
}
function beginEdit() { return snapshot(); }
function endEdit(before) {
  if (before === snapshot()) return;
  E.undo.push(before); E.redo = [];
  if (E.undo.length > 500) E.undo.shift();
  changed();
}
function changed() {
  E.dirty = snapshot() !== E.savedSnapshot;
  $('save').classList.toggle('dirty', E.dirty);
  $('undo').disabled = !E.undo.length; $('redo').disabled = !E.redo.length;
  status(E.dirty ? 'Unsaved changes (kept in the recovery file)' : 'All changes saved', E.dirty ? '' : 'saved');
  clearTimeout(E.recoveryTimer);
  E.recoveryTimer = setTimeout(() => { E.recoveryWrite = writeRecovery(); }, 300);
  showWord(); redraw();
}
async function writeRecovery() {
  const url = api(`take/${E.takeId}/recovery`);
  if (!E.dirty) { await fetch(url, { method: 'DELETE' }); return; }
  await fetch(url, { method: 'PUT', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ version: 1, name: E.take.name, savedAt: new Date().toISOString(), edit: E.edit }) });
}
function undo() { if (!E.undo.length) return; E.redo.push(snapshot()); E.edit = JSON.parse(E.undo.pop()); changed(); }
function redo() { if (!E.redo.length) return; E.undo.push(snapshot()); E.edit = JSON.parse(E.redo.pop()); changed(); }

/** Keeps a word's phones inside it after one of its edges moved. */
function fitPhones(i) {
  const w = E.edit.words[i];
  const idx = E.take.phones.map((p, k) => (p.word === i ? k : -1)).filter((k) => k >= 0);
  if (!idx.length) return;
  for (const k of idx) {
    const p = E.edit.phones[k];
    p.start = Math.min(Math.max(p.start, w.start), w.end); p.end = Math.min(Math.max(p.end, p.start), w.end);
  }
  E.edit.phones[idx[0]].start = w.start; E.edit.phones[idx[idx.length - 1]].end = w.end;
}

/** Moves word i's edge ('start' or 'end') to t, with the neighbour that shares it. */
function moveWordEdge(i, edge, t) {
  const words = E.edit.words, w = words[i];
  if (edge === 'start') {
    const prev = i > 0 ? words[i - 1] : null, shared = prev && Math.abs(prev.end - w.start) < SAME_EDGE;
    const lo = prev ? (shared ? prev.start + MIN_WORD : prev.end) : 0;
    t = Math.min(Math.max(t, lo), w.end - MIN_WORD);
    if (shared) { prev.end = t; prev.lock = true; fitPhones(i - 1); }
    w.start = t;
  } else {
    const next = i + 1 < words.length ? words[i + 1] : null, shared = next && Math.abs(next.start - w.end) < SAME_EDGE;
    const hi = next ? (shared ? next.end - MIN_WORD : next.start) : duration();
    t = Math.max(Math.min(t, hi), w.start + MIN_WORD);
    if (shared) { next.start = t; next.lock = true; fitPhones(i + 1); }
    w.end = t;
  }
  w.lock = true;
  fitPhones(i);
}

function keepEdge(edge) {
  if (E.selected < 0) { status('Select a word first (click it)'); return; }
  const before = beginEdit();
  moveWordEdge(E.selected, edge, E.playhead);
  endEdit(before);
}

function toggleLock() {
  const i = E.selected;
  if (i < 0) return;
  const before = beginEdit(), w = E.edit.words[i], tw = E.take.words[i];
  if (w.lock) {
    // Unlock: back where the aligner had it (a corrected word) or where it was loaded: Save then
    // re-aligns its neighbours around it (docs/corrections.md, "Undo a correction").
    w.lock = false;
    if (tw.locked && tw.alignerStart >= 0) { w.start = tw.alignerStart; w.end = tw.alignerEnd; }
    else { w.start = E.base.words[i].start; w.end = E.base.words[i].end; }
    fitPhones(i);
  } else {
    w.lock = true;
  }
  endEdit(before);
}

function setDominance(on, value) {
  if (E.selected < 0) return;
  const before = beginEdit();
  E.edit.words[E.selected].dominance = on ? Number(value) : null;
  endEdit(before);
}
function setEmotion(value) {
  if (E.selected < 0) return;
  const before = beginEdit();
  E.edit.words[E.selected].emotion = value;
  endEdit(before);
}

// ---------------------------------------------------------------- inspector, flags
function select(i, scroll = true) {
  E.selected = i; E.range = null;
  if (i >= 0 && scroll) { const w = E.edit.words[i]; reveal(w.start, w.end); }
  showWord(); redraw();
}
function showWord() {
  const i = E.selected;
  $('wordEmpty').hidden = i >= 0; $('wordForm').hidden = i < 0;
  if (i < 0 || !E.take) return;
  const w = E.edit.words[i], tw = E.take.words[i];
  $('wText').textContent = tw.text;
  const moved = isMoved(i);
  $('wLock').textContent = w.lock ? (moved || !tw.locked ? 'locked · unsaved' : 'locked') : 'unlocked';
  $('wLock').className = 'badge ' + (w.lock ? (moved || !tw.locked ? 'pending' : 'locked') : '');
  $('wStart').textContent = `${w.start.toFixed(3)} s  (frame ${Math.round(w.start * E.take.fps)})`;
  $('wEnd').textContent = `${w.end.toFixed(3)} s  (frame ${Math.round(w.end * E.take.fps)})`;
  $('wConf').textContent = tw.confidence.toFixed(2) + (tw.source ? `  (${tw.source})` : '');
  $('wEdit').textContent = tw.edit;
  $('wDomOn').checked = w.dominance !== null && w.dominance !== undefined;
  $('wDom').disabled = !$('wDomOn').checked;
  $('wDom').value = w.dominance ?? 0.8;
  $('wDomVal').textContent = $('wDomOn').checked ? Number(w.dominance).toFixed(2) : 'default';
  $('wEmotion').value = w.emotion || '';
  $('wNote').textContent = tw.note || '';
}
function showFlags() {
  const list = $('flags'); list.textContent = '';
  const flagged = E.take.words.map((w, i) => ({ w, i })).filter(({ w }) => w.issue !== 'ok');
  $('flagCount').textContent = flagged.length;
  for (const { w, i } of flagged) {
    const li = document.createElement('li');
    li.className = w.issue;
    li.innerHTML = '<span class="t"></span><span class="w"></span><span class="why"></span>';
    li.querySelector('.t').textContent = w.start.toFixed(2);
    li.querySelector('.w').textContent = w.text;
    li.querySelector('.why').textContent = w.note || w.issue;
    li.title = w.note || w.issue;
    li.onclick = () => { select(i); E.playhead = w.start; updateHead(); updateClock(); };
    list.appendChild(li);
  }
  if (!flagged.length) list.innerHTML = '<li class="muted">Nothing flagged: no suspected mismatch, no low-confidence word.</li>';
}
function nextFlag() {
  const n = E.take.words.length;
  for (let k = 1; k <= n; k++) { const i = (E.selected + k + n) % n; if (E.take.words[i].issue !== 'ok') { select(i); E.playhead = E.edit.words[i].start; updateHead(); updateClock(); return; } }
}

// ---------------------------------------------------------------- pointer
function rowAt(y) { for (const [name, r] of Object.entries(rows)) if (y >= r.y && y < r.y + r.h + ROW.gap) return name; return null; }
function wordEdgeAt(x) {
  let best = null;
  E.edit.words.forEach((w, i) => {
    for (const edge of ['start', 'end']) {
      const d = Math.abs(tx(w[edge]) - x);
      if (d <= EDGE_PX && (!best || d < best.d)) best = { i, edge, d };
    }
  });
  return best;
}
function phoneEdgeAt(x) {
  let best = null;
  const ph = E.edit.phones, meta = E.take.phones;
  for (let k = 0; k + 1 < ph.length; k++) {
    if (meta[k].word !== meta[k + 1].word || Math.abs(ph[k].end - ph[k + 1].start) > SAME_EDGE) continue;
    const d = Math.abs(tx(ph[k].end) - x);
    if (d <= EDGE_PX && (!best || d < best.d)) best = { k, d };
  }
  return best;
}
function snap(t, x, alt) {
  if (alt) { E.snapHint = null; return t; }
  let best = null;
  for (const o of E.take.onsets) { const d = Math.abs(tx(o) - x); if (d <= SNAP_PX && (best === null || d < best.d)) best = { o, d }; }
  E.snapHint = best ? best.o : null;
  return best ? best.o : t;
}
function localXY(ev) { const r = canvas.getBoundingClientRect(); return [ev.clientX - r.left, ev.clientY - r.top]; }

canvas.addEventListener('pointerdown', (ev) => {
  if (!E.take) return;
  const [x, y] = localXY(ev), row = rowAt(y);
  canvas.setPointerCapture(ev.pointerId);
  if (row === 'ruler') { stop(); E.drag = { kind: 'scrub' }; scrubTo(x); return; }
  if (row === 'words') {
    const edge = wordEdgeAt(x);
    if (edge) { E.drag = { kind: 'word', ...edge, before: beginEdit() }; return; }
    const t = xt(x), i = E.edit.words.findIndex((w) => t >= w.start && t <= w.end);
    select(i, false);
    if (ev.detail === 2 && i >= 0) playSelection();
    return;
  }
  if (row === 'phones') {
    const edge = phoneEdgeAt(x);
    if (edge) { E.drag = { kind: 'phone', ...edge, before: beginEdit() }; return; }
    const t = xt(x), k = E.edit.phones.findIndex((p) => t >= p.start && t <= p.end);
    if (k >= 0) select(E.take.phones[k].word, false);
    return;
  }
  // waveform / spectrogram: click sets the playhead, shift+drag selects a range
  const t = xt(x);
  if (ev.shiftKey) { E.drag = { kind: 'range' }; E.range = [t, t]; redraw(); return; }
  E.range = null; E.playhead = Math.max(0, Math.min(duration(), t)); stop();
  E.drag = { kind: 'scrub' };
  updateHead(); updateClock(); redraw();
});
function scrubTo(x) {
  E.playhead = Math.max(0, Math.min(duration(), xt(x)));
  scrubGrain(E.playhead); updateHead(); updateClock(); redraw();
}
canvas.addEventListener('pointermove', (ev) => {
  if (!E.take) return;
  const [x, y] = localXY(ev), d = E.drag;
  if (!d) {
    const row = rowAt(y);
    canvas.style.cursor = (row === 'words' && wordEdgeAt(x)) || (row === 'phones' && phoneEdgeAt(x)) ? 'ew-resize'
      : row === 'ruler' ? 'col-resize' : 'default';
    return;
  }
  if (d.kind === 'scrub') { scrubTo(x); return; }
  if (d.kind === 'range') { E.range[1] = Math.max(0, Math.min(duration(), xt(x))); redraw(); return; }
  const t = snap(xt(x), x, ev.altKey);
  if (d.kind === 'word') { moveWordEdge(d.i, d.edge, t); if (E.selected !== d.i) E.selected = d.i; showWord(); }
  if (d.kind === 'phone') {
    const ph = E.edit.phones, a = ph[d.k], b = ph[d.k + 1];
    const v = Math.min(Math.max(t, a.start + MIN_PHONE), b.end - MIN_PHONE);
    a.end = v; b.start = v; E.edit.words[E.take.phones[d.k].word].lock = true;
  }
  redraw();
});
canvas.addEventListener('pointerup', (ev) => {
  const d = E.drag; E.drag = null; E.snapHint = null;
  canvas.releasePointerCapture(ev.pointerId);
  if (d && (d.kind === 'word' || d.kind === 'phone')) endEdit(d.before);
  redraw();
});
canvas.addEventListener('wheel', (ev) => {
  ev.preventDefault();
  const [x] = localXY(ev);
  if (ev.ctrlKey || ev.metaKey) { zoom(Math.exp(ev.deltaY * 0.0025), x); return; }
  const delta = Math.abs(ev.deltaX) > Math.abs(ev.deltaY) ? ev.deltaX : ev.deltaY;
  E.view.start += delta * E.view.spp; clampView(); redraw();
}, { passive: false });
function overviewTo(ev) {
  const r = ov.getBoundingClientRect(), t = (ev.clientX - r.left) / r.width * duration();
  E.view.start = t - W * E.view.spp / 2; clampView(); redraw();
}
ov.addEventListener('pointerdown', (ev) => { ov.setPointerCapture(ev.pointerId); E.ovDrag = true; overviewTo(ev); });
ov.addEventListener('pointermove', (ev) => { if (E.ovDrag) overviewTo(ev); });
ov.addEventListener('pointerup', () => { E.ovDrag = false; });

// ---------------------------------------------------------------- keys and buttons
window.addEventListener('keydown', (ev) => {
  if (ev.target.tagName === 'INPUT' || ev.target.tagName === 'SELECT') return;
  const k = ev.key, ctrl = ev.ctrlKey || ev.metaKey;
  if (ctrl && (k === 's' || k === 'S')) { ev.preventDefault(); save(); return; }
  if (ctrl && (k === 'z' || k === 'Z')) { ev.preventDefault(); if (ev.shiftKey) redo(); else undo(); return; }
  if (ctrl && (k === 'y' || k === 'Y')) { ev.preventDefault(); redo(); return; }
  if (ctrl) return;
  if (k === ' ') { ev.preventDefault(); togglePlay(); }
  else if (k === 'p' || k === 'P') playSelection();
  else if (k === '[') keepEdge('start');
  else if (k === ']') keepEdge('end');
  else if (k === 'l' || k === 'L') toggleLock();
  else if (k === 'n' || k === 'N') nextFlag();
  else if (k === 'ArrowRight') { ev.preventDefault(); select(Math.min(E.edit.words.length - 1, E.selected + 1)); }
  else if (k === 'ArrowLeft') { ev.preventDefault(); select(Math.max(0, E.selected - 1)); }
  else if (k === '+' || k === '=') zoom(0.7);
  else if (k === '-') zoom(1 / 0.7);
  else if (k === '0') fit();
  else if (k === 'Home') { E.playhead = 0; updateHead(); updateClock(); reveal(0, 0); redraw(); }
  else if (k === 'End') { E.playhead = duration(); updateHead(); updateClock(); reveal(duration(), duration()); redraw(); }
});
$('play').onclick = togglePlay;
$('playSel').onclick = playSelection;
$('keepStart').onclick = () => keepEdge('start');
$('keepEnd').onclick = () => keepEdge('end');
$('lock').onclick = toggleLock;
$('undo').onclick = undo;
$('redo').onclick = redo;
$('zoomIn').onclick = () => zoom(0.7);
$('zoomOut').onclick = () => zoom(1 / 0.7);
$('zoomFit').onclick = fit;
$('save').onclick = () => save();
$('wDomOn').onchange = () => setDominance($('wDomOn').checked, $('wDom').value);
$('wDom').oninput = () => { $('wDomVal').textContent = Number($('wDom').value).toFixed(2); };
$('wDom').onchange = () => setDominance(true, $('wDom').value);
$('wEmotion').onchange = () => setEmotion($('wEmotion').value);
for (const b of document.querySelectorAll('#strategy button')) b.onclick = () => loadKeys(b.dataset.strategy).catch(fail);
$('queue').onchange = () => {
  if (E.dirty && !confirm('This take has unsaved changes (kept in its recovery file). Open another take?')) { $('queue').value = E.takeId; return; }
  openTake(Number($('queue').value)).catch(fail);
};
window.addEventListener('beforeunload', (ev) => { if (E.dirty) { ev.preventDefault(); ev.returnValue = ''; } });

// ---------------------------------------------------------------- save
async function save() {
  if (!E.take || E.saving) return;
  E.saving = true; $('save').disabled = true;
  status('Saving: writing the corrections and re-aligning…');
  try {
    // Save removes the recovery file. A recovery write still to come would put it back after
    // that, and the next open would offer saved edits as unsaved: drop a pending one, and let
    // one already sent finish first.
    clearTimeout(E.recoveryTimer);
    await (E.recoveryWrite || Promise.resolve()).catch(() => {});
    const words = E.edit.words.map((w, i) => {
      let { start, end } = w;
      // A lock on a word you did not move: 1 ms more makes it a correction of yours under the
      // corrections rules (times more than 0.5 ms from the run's), so it is locked exactly.
      if (w.lock && !E.take.words[i].locked && !isMoved(i)) {
        // Into a gap after the word if there is one, else before it, else the neighbour gives way.
        const next = E.edit.words[i + 1], prev = E.edit.words[i - 1];
        const roomAfter = (next ? next.start : duration()) - end, roomBefore = start - (prev ? prev.end : 0);
        if (roomAfter < 0.001 && roomBefore >= 0.001) start -= 0.001;
        else end = Math.min(end + 0.001, duration());
      }
      return { start, end, dominance: w.dominance ?? null, emotion: w.emotion || '' };
    });
    const r = await fetch(api(`take/${E.takeId}/save`), { method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ words, phones: E.edit.phones }) });
    const body = await r.json();
    if (!r.ok) throw new Error(body.error);
    applyState(body.state, true);
    E.keys = {};
    await loadKeys(E.strategy);
    const counts = {};
    for (const w of body.state.words) counts[w.edit] = (counts[w.edit] || 0) + 1;
    const summary = Object.entries(counts).map(([k, v]) => `${v} ${k}`).join(', ');
    status(`Saved in ${body.seconds.toFixed(2)} s: ${summary}; wrote ${body.written.length} files`, 'saved');
    $('statusRight').textContent = body.written.map((p) => p.split('/').pop()).join('  ');
    document.body.dataset.saved = String(Number(document.body.dataset.saved || 0) + 1);
  } catch (e) {
    status('Save failed: ' + e.message, 'error');
    banner(e.message, true);
  } finally {
    E.saving = false; $('save').disabled = false;
  }
}

// ---------------------------------------------------------------- loading
function banner(text, error = false, actions = []) {
  const b = $('banner'); b.hidden = false; b.className = error ? 'error' : ''; b.textContent = text;
  for (const [label, fn] of actions) { const btn = document.createElement('button'); btn.textContent = label; btn.onclick = () => { b.hidden = true; fn(); }; b.appendChild(btn); }
  if (!actions.length) { const btn = document.createElement('button'); btn.textContent = 'Dismiss'; btn.onclick = () => { b.hidden = true; }; b.appendChild(btn); }
}
function fail(e) { console.error(e); status(String(e.message || e), 'error'); banner(String(e.message || e), true); }

function applyState(take, keepView) {
  E.take = take;
  E.edit = {
    words: take.words.map((w) => ({ start: w.start, end: w.end, dominance: w.dominance, emotion: w.emotion || '', lock: w.locked })),
    phones: take.phones.map((p) => ({ start: p.start, end: p.end })),
  };
  E.base = JSON.parse(snapshot());
  E.savedSnapshot = snapshot();
  E.undo = []; E.redo = []; E.dirty = false;
  if (!keepView) fit();
  $('save').classList.remove('dirty');
  $('undo').disabled = true; $('redo').disabled = true;
  showWord(); redraw();
  setTimeout(showFlags, 0);  // after the first frame
}

async function openTake(id) {
  stop();
  E.takeId = id; E.selected = -1; E.range = null; E.playhead = 0; E.keys = {};
  E.pyramid = null; E.spec = null; E.audio = null; E.waveformDrawnAt = 0;
  status('Opening the take…');
  const peaksP = getBytes(api(`take/${id}/peaks`));  // in parallel: the waveform is the first thing drawn
  const take = await getJson(api(`take/${id}`));
  performance.mark('speaku2-state');
  applyState(take, false);
  document.title = `${take.name} · Speak U2 editor`;
  const emo = $('wEmotion'); emo.textContent = '';
  for (const e of take.emotions.filter((x) => x !== 'none')) { const o = document.createElement('option'); o.value = e; o.textContent = e || '(none)'; emo.appendChild(o); }
  // The waveform first (small), then the rest in parallel.
  const peaks = new Int8Array(await peaksP);
  performance.mark('speaku2-peaks');
  E.pyramid = new PeakPyramid(peaks, take.peakBinSamples / take.sampleRateHz);
  redraw();
  const specP = getBytes(api(`take/${id}/spectrogram`)).then((b) => { E.spec = new SpectrogramTiles(new Uint8Array(b), 129, 0.01); redraw(); });
  const audioP = getBytes(api(`take/${id}/audio.wav`)).then((b) => new AudioContext().decodeAudioData(b)).then((buf) => { E.audio = buf; redraw(); });
  const headP = (async () => {
    // three.js (700 kB) loads after the waveform is on screen, not before it.
    const { HeadView } = await import('./head.js');
    if (!E.head) E.head = new HeadView($('head'));
    await E.head.load(await getBytes(api(`take/${id}/head.glb`)));
    await loadKeys(take.strategy === 'classic' ? 'classic' : 'natural');
    $('headName').textContent = `${take.strategy} strategy · fps ${take.fps}`;
  })();
  await Promise.all([specP, audioP, headP]);
  status(`${take.name}: ${take.words.length} words, ${fmtTime(take.audioSec)}, aligned with ${take.aligner}`);
  if (take.recovery && take.recovery.edit && take.recovery.edit.words && take.recovery.edit.words.length === take.words.length) {
    banner(`Unsaved edits of ${take.name} from ${take.recovery.savedAt} were kept in the recovery file.`, false, [
      ['Restore them', () => { const before = beginEdit(); E.edit = take.recovery.edit; endEdit(before); }],
      ['Discard', () => fetch(api(`take/${id}/recovery`), { method: 'DELETE' })],
    ]);
  }
  E.ready = true;
  document.body.dataset.ready = '1';
}

async function main() {
  try {
    E.queue = await getJson(api('queue'));
    const q = $('queue'); q.textContent = '';
    for (const t of E.queue) {
      const o = document.createElement('option'); o.value = t.id;
      const issues = t.mismatches + t.lowConfidence;
      o.textContent = `${t.name}${issues ? `  (${t.mismatches} mismatch, ${t.lowConfidence} low)` : ''}`;
      q.appendChild(o);
    }
    await openTake(E.queue[0].id);
  } catch (e) { fail(e); }
}
layout();
main();
