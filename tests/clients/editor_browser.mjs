// Drives the editor page in Debian's chromium (playwright-core; never a downloaded browser).
// Usage: node editor_browser.mjs URL OUTDIR SCREENSHOT.png  (URL as speaku2 edit printed it)
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const here = path.dirname(new URL(import.meta.url).pathname);
const require = createRequire(path.join(here, '../../tools/package.json'));
const { chromium } = require('playwright-core');

const [url, outDir, shot] = process.argv.slice(2);
const name = 'LJ001-0001';
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function waitFor(cond, ms, what) {
  const end = Date.now() + ms;
  while (Date.now() < end) { if (await cond()) return true; await sleep(50); }
  check(false, `${what} (timed out after ${ms} ms)`);
  return false;
}

// 1. Without the token (or with another one) nothing is served.
const origin = new URL(url).origin;
for (const p of ['/', '/api/queue', `/${'0'.repeat(32)}/api/queue`]) {
  const r = await fetch(origin + p);
  check(r.status === 403, `GET ${p} without the token is refused (${r.status})`);
}
const okQueue = await fetch(url + 'api/queue');
check(okQueue.status === 200, `GET api/queue with the token is served (${okQueue.status})`);

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless=new', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--autoplay-policy=no-user-gesture-required'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 860 }, deviceScaleFactor: 1 });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: 60000 });
  console.log(`     page ready in ${Date.now() - t0} ms`);
  check(errors.length === 0, `no script errors (${errors.join('; ')})`);

  // 2. Pixels: the waveform row has the waveform's colour, the head canvas has a lit face.
  const pixels = await page.evaluate(() => {
    const E = window.__editor;
    const tl = document.getElementById('timeline'), g = tl.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    const r = E.rows.wave;  // the middle 60 px of the waveform row, where speech always reaches
    const img = g.getImageData(0, Math.round((r.y + r.h / 2 - 30) * dpr), tl.width, Math.round(60 * dpr)).data;
    let wave = 0;
    for (let i = 0; i < img.length; i += 4) if (img[i + 2] > 200 && img[i] < 120) wave++;
    const head = document.getElementById('head');
    const c = document.createElement('canvas'); c.width = head.width; c.height = head.height;
    const cg = c.getContext('2d'); cg.drawImage(head, 0, 0);
    const hd = cg.getImageData(0, 0, c.width, c.height).data;
    let face = 0, colours = new Set();
    for (let i = 0; i < hd.length; i += 4) {
      if (hd[i + 3] > 0 && hd[i] > 110 && hd[i] > hd[i + 2] + 25) face++;
      colours.add((hd[i] >> 4) << 8 | (hd[i + 1] >> 4) << 4 | (hd[i + 2] >> 4));
    }
    return { wave, waveTotal: img.length / 4, face, headTotal: hd.length / 4, colours: colours.size, words: E.edit.words.length };
  });
  check(pixels.wave > pixels.waveTotal * 0.03, `waveform drawn: ${pixels.wave} of ${pixels.waveTotal} pixels in its colour`);
  check(pixels.face > pixels.headTotal * 0.02 && pixels.colours > 20,
    `3D head drawn: ${pixels.face} skin-lit pixels of ${pixels.headTotal}, ${pixels.colours} colours`);
  check(pixels.words === 27, `27 words on the word tier (${pixels.words})`);

  // 3. Drag the end of word 6 ("with", index 5) 14 px later, Alt held so it does not snap.
  const where = await page.evaluate(() => {
    const E = window.__editor, tl = document.getElementById('timeline').getBoundingClientRect();
    const w = E.edit.words[5];
    return { x: tl.left + (w.end - E.view.start) / E.view.spp, y: tl.top + E.rows.words.y + E.rows.words.h / 2, before: w.end };
  });
  const wordsY = where.y;
  await page.keyboard.down('Alt');
  await page.mouse.move(where.x, wordsY);
  await page.mouse.down();
  for (let k = 1; k <= 14; k++) await page.mouse.move(where.x + k, wordsY);
  await page.mouse.up();
  await page.keyboard.up('Alt');
  const moved = await page.evaluate(() => window.__editor.edit.words[5].end);
  check(moved > where.before + 0.05, `the boundary moved with the pointer: ${where.before.toFixed(3)} -> ${moved.toFixed(3)} s`);
  await waitFor(() => fs.existsSync(path.join(outDir, '.speaku2', `${name}.edit-recovery.json`)), 3000,
    'the unsaved edit is in the recovery file');
  await page.keyboard.press('Control+z');
  const undone = await page.evaluate(() => window.__editor.edit.words[5].end);
  check(Math.abs(undone - where.before) < 1e-9, `Ctrl+Z undoes the drag (${undone.toFixed(3)} s)`);
  await page.keyboard.press('Control+Shift+z');
  const redone = await page.evaluate(() => window.__editor.edit.words[5].end);
  check(Math.abs(redone - moved) < 1e-9, `Ctrl+Shift+Z redoes it (${redone.toFixed(3)} s)`);

  // Recovery: the page reloaded (as after a crash or Ctrl-C) offers the unsaved edit back.
  const recoveryFile = path.join(outDir, '.speaku2', `${name}.edit-recovery.json`);
  await waitFor(() => {
    try { return Math.abs(JSON.parse(fs.readFileSync(recoveryFile, 'utf8')).edit.words[5].end - moved) < 1e-9; } catch { return false; }
  }, 3000, 'the recovery file holds the redone edit');
  await page.reload();
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: 60000 });
  const offer = await page.textContent('#banner');
  check(/Unsaved edits of LJ001-0001 from .* were kept in the recovery file/.test(offer), `after a reload the page offers them: ${offer}`);
  await page.click('#banner button:has-text("Restore them")');
  const restored = await page.evaluate(() => window.__editor.edit.words[5].end);
  check(Math.abs(restored - moved) < 1e-9, `Restore brings the edit back (${restored.toFixed(3)} s)`);

  // 4. Save: the corrections file holds the dragged time, the outputs are re-aligned around it.
  // Restore left a recovery write pending (300 ms). The save's answer is held back 600 ms, so
  // that write would come due while Save is under way and put back the recovery file Save
  // removed (seen as a flaky failure of the check below before Save dropped the pending write).
  await page.route('**/save', async (route) => {
    const response = await route.fetch();
    await sleep(600);
    await route.fulfill({ response });
  });
  await page.click('#save');
  await page.waitForFunction(() => document.body.dataset.saved === '1', null, { timeout: 60000 });
  await page.unroute('**/save');
  await sleep(400);
  const corrections = JSON.parse(fs.readFileSync(path.join(outDir, `${name}.edit.json`), 'utf8'));
  check(Math.abs(corrections.words[5].end - moved) < 1e-6, `${name}.edit.json: 'with' ends at ${corrections.words[5].end}`);
  const words = fs.readFileSync(path.join(outDir, `${name}.words.tsv`), 'utf8').trim().split('\n').map((l) => l.split('\t'));
  check(Math.abs(Number(words[5][1]) - moved) < 1e-6, `${name}.words.tsv: 'with' ends at ${words[5][1]} (the dragged time)`);
  check(Number(words[6][0]) >= moved - 1e-6, `${name}.words.tsv: 'which' starts after it (${words[6][0]})`);
  const review = fs.readFileSync(path.join(outDir, `${name}.review.txt`), 'utf8');
  check(/: [12] corrected( \([^)]*\))?, \d+ kept, \d+ re-aligned/.test(review), `the review reports the correction: ${review.split('\n')[1]}`);
  const status = await page.textContent('#statusText');
  check(/^Saved in /.test(status), `status: ${status}`);
  check(!fs.existsSync(path.join(outDir, '.speaku2', `${name}.edit-recovery.json`)), 'the recovery file is gone after Save');
  const lockedOnPage = await page.evaluate(() => window.__editor.take.words[5].locked);
  check(lockedOnPage === true, "the page shows 'with' locked after Save");

  // 5. The README's screenshot: zoomed on the correction, a word selected, the head mid-word.
  await page.evaluate(() => {
    const E = window.__editor;
    E.view.spp = 4.2 / document.getElementById('timeline').clientWidth; E.view.start = 0.55;
    E.playhead = 1.62; window.__editor.selected = 5;
  });
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowLeft');
  await page.evaluate(() => { const E = window.__editor; E.playhead = 1.62; E.head.setTime(1.62); document.getElementById('clock').textContent = '0:01.620'; });
  await sleep(300);
  await page.screenshot({ path: shot });
  check(fs.statSync(shot).size > 50000, `screenshot written (${fs.statSync(shot).size} bytes)`);
} finally {
  await browser.close();
}
console.log(failures ? `${failures} checks failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
