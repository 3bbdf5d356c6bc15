// The measurements of bench/editor_speed.sh. Usage: node editor_speed.mjs LONG_URL LINE_URL
import path from 'node:path';
import { createRequire } from 'node:module';

const here = path.dirname(new URL(import.meta.url).pathname);
const { chromium } = createRequire(path.join(here, '../tools/package.json'))('playwright-core');
const [longUrl, lineUrl] = process.argv.slice(2);
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
const pct = (xs, p) => { const s = [...xs].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.floor(p * s.length))]; };

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless=new', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 860 } });
  const loads = [];
  for (let run = 0; run < 3; run++) {
    await page.goto(longUrl);
    await page.waitForFunction(() => document.body.dataset.waveform === 'drawn', null, { timeout: 60000 });
    const t = await page.evaluate(() => {
      const at = (name) => performance.getEntriesByName(name)[0].startTime;
      const nav = performance.getEntriesByType('navigation')[0];
      return { drawn: at('speaku2-waveform-drawn'), state: at('speaku2-state'), peaks: at('speaku2-peaks'), dom: nav.domContentLoadedEventEnd };
    });
    console.log(`  load ${run + 1}: page and scripts ${(t.dom / 1000).toFixed(2)} s, take state ${(t.state / 1000).toFixed(2)} s, peaks ${(t.peaks / 1000).toFixed(2)} s, waveform drawn ${(t.drawn / 1000).toFixed(2)} s`);
    loads.push(t.drawn);
  }
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: 120000 });
  const info = await page.evaluate(() => ({ sec: window.__editor.take.audioSec, words: window.__editor.take.words.length }));
  console.log(`waveform of a ${info.sec.toFixed(0)} s take (${info.words} words) on screen after ${loads.map((t) => (t / 1000).toFixed(2)).join(', ')} s (median ${(median(loads) / 1000).toFixed(2)} s; target 2 s)`);

  for (const [label, secOnScreen] of [['zoomed to 10 s', 10], ['whole take', info.sec]]) {
    const where = await page.evaluate((s) => {
      const E = window.__editor, tl = document.getElementById('timeline');
      const i = E.edit.words.findIndex((w) => w.start > E.take.audioSec / 2);
      E.view.spp = s / tl.clientWidth; E.view.start = Math.max(0, E.edit.words[i].end - s / 2);
      E.frameTimes.length = 0;
      const r = tl.getBoundingClientRect();
      return { x: r.left + (E.edit.words[i].end - E.view.start) / E.view.spp, y: r.top + E.rows.words.y + E.rows.words.h / 2 };
    }, secOnScreen);
    await page.evaluate(() => new Promise(requestAnimationFrame));
    await page.evaluate(() => { window.__editor.frameTimes.length = 0; });
    await page.keyboard.down('Alt');
    await page.mouse.move(where.x, where.y);
    await page.mouse.down();
    const t0 = Date.now();
    for (let k = 0; k < 120; k++) {
      await page.mouse.move(where.x + (k % 40) - 20, where.y);
      await page.evaluate(() => new Promise(requestAnimationFrame));
    }
    const wall = Date.now() - t0;
    await page.mouse.up();
    await page.keyboard.up('Alt');
    const frames = await page.evaluate(() => [...window.__editor.frameTimes]);
    console.log(`drag, ${label}: ${frames.length} frames drawn for 120 moves; draw time per frame median ${median(frames).toFixed(2)} ms, 95th percentile ${pct(frames, 0.95).toFixed(2)} ms, max ${Math.max(...frames).toFixed(2)} ms (budget 16.7 ms); ${(wall / 120).toFixed(1)} ms per move including the test's round trip`);
  }
} finally {
  await browser.close();
}

// Save on the 10 s line: move the end of word 6 by +-40 ms each time, through the API.
const state = await (await fetch(lineUrl + 'api/take/0')).json();
const seconds = [];
for (let k = 0; k < 5; k++) {
  const words = state.words.map((w) => ({ start: w.start, end: w.end }));
  words[5].end += k % 2 ? -0.04 : 0.04;
  const r = await fetch(lineUrl + 'api/take/0/save', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ words }) });
  const body = await r.json();
  if (!r.ok) throw new Error(body.error);
  seconds.push(body.seconds);
}
console.log(`save + re-align of a ${state.audioSec.toFixed(1)} s line (${state.aligner} aligner): ${seconds.map((s) => s.toFixed(2)).join(', ')} s (median ${median(seconds).toFixed(2)} s; target 1 s)`);
