// Waveform and spectrogram data for drawing: a min/max pyramid over the server's peak bins (so a
// 10-minute take costs the same per frame as a 10-second one), and the spectrogram as image
// tiles drawn scaled.

/** Min/max pyramid. Level 0: the server's bins (min, max as int8, binSec each); level k+1
 *  halves the bins of level k. */
export class PeakPyramid {
  constructor(int8, binSec) {
    this.binSec = binSec;
    this.levels = [int8];
    let cur = int8;
    while (cur.length > 4096) {
      const n = Math.ceil(cur.length / 4) * 2, next = new Int8Array(n);
      for (let i = 0, j = 0; i < cur.length; i += 4, j += 2) {
        const hasB = i + 2 < cur.length;
        next[j] = hasB ? Math.min(cur[i], cur[i + 2]) : cur[i];
        next[j + 1] = hasB ? Math.max(cur[i + 1], cur[i + 3]) : cur[i + 1];
      }
      this.levels.push(next);
      cur = next;
    }
  }

  /** Per pixel column x of `columns`, [min, max] in [-1, 1] of [t0 + x·spp, t0 + (x+1)·spp). */
  columns(t0, spp, columns) {
    let level = 0;
    while (level + 1 < this.levels.length && this.binSec * 2 ** (level + 1) <= spp) level++;
    const data = this.levels[level], bin = this.binSec * 2 ** level, bins = data.length / 2;
    const out = new Float32Array(columns * 2);
    for (let x = 0; x < columns; x++) {
      let a = Math.floor((t0 + x * spp) / bin), b = Math.floor((t0 + (x + 1) * spp) / bin);
      if (b <= a) b = a + 1;
      a = Math.max(0, a); b = Math.min(bins, b);
      let lo = 0, hi = 0;
      if (a < b) {
        lo = 127; hi = -127;
        for (let i = a; i < b; i++) { lo = Math.min(lo, data[2 * i]); hi = Math.max(hi, data[2 * i + 1]); }
      }
      out[2 * x] = lo / 127; out[2 * x + 1] = hi / 127;
    }
    return out;
  }
}

/** Min/max per column from the decoded samples, for zoom levels finer than the peak bins. */
export function sampleColumns(samples, rate, t0, spp, columns) {
  const out = new Float32Array(columns * 2);
  for (let x = 0; x < columns; x++) {
    let a = Math.floor((t0 + x * spp) * rate), b = Math.floor((t0 + (x + 1) * spp) * rate);
    if (b <= a) b = a + 1;
    a = Math.max(0, a); b = Math.min(samples.length, b);
    let lo = 0, hi = 0;
    if (a < b) { lo = 1; hi = -1; for (let i = a; i < b; i++) { const v = samples[i]; if (v < lo) lo = v; if (v > hi) hi = v; } }
    out[2 * x] = lo; out[2 * x + 1] = hi;
  }
  return out;
}

// A perceptual dark-to-bright colour map (close to "inferno"), 5 stops interpolated.
const STOPS = [[0, [8, 9, 14]], [0.3, [60, 18, 92]], [0.55, [170, 48, 80]], [0.8, [242, 132, 36]], [1, [252, 240, 160]]];
const LUT = (() => {
  const lut = new Uint8ClampedArray(256 * 3);
  for (let v = 0; v < 256; v++) {
    const t = v / 255;
    let k = 0;
    while (k < STOPS.length - 2 && t > STOPS[k + 1][0]) k++;
    const [t0, c0] = STOPS[k], [t1, c1] = STOPS[k + 1], f = (t - t0) / (t1 - t0);
    for (let c = 0; c < 3; c++) lut[v * 3 + c] = c0[c] + (c1[c] - c0[c]) * f;
  }
  return lut;
})();

/** Spectrogram frames (uint8, `bins` per frame, hopSec apart) as canvas tiles, low bins at the bottom. */
export class SpectrogramTiles {
  constructor(bytes, bins, hopSec) {
    this.bins = bins; this.hopSec = hopSec;
    this.frames = Math.floor(bytes.length / bins);
    this.tileFrames = 2048;
    this.tiles = [];
    for (let f0 = 0; f0 < this.frames; f0 += this.tileFrames) {
      const w = Math.min(this.tileFrames, this.frames - f0);
      const canvas = document.createElement('canvas');
      canvas.width = w; canvas.height = bins;
      const ctx = canvas.getContext('2d'), img = ctx.createImageData(w, bins);
      for (let x = 0; x < w; x++) {
        const base = (f0 + x) * bins;
        for (let k = 0; k < bins; k++) {
          const v = bytes[base + k], p = ((bins - 1 - k) * w + x) * 4;
          img.data[p] = LUT[v * 3]; img.data[p + 1] = LUT[v * 3 + 1]; img.data[p + 2] = LUT[v * 3 + 2]; img.data[p + 3] = 255;
        }
      }
      ctx.putImageData(img, 0, 0);
      this.tiles.push({ f0, w, canvas });
    }
  }

  /** Draws [t0, t0 + width·spp) into ctx at (x, y, width, height); `maxBin` crops the top. */
  draw(ctx, t0, spp, x, y, width, height, maxBin) {
    const f0 = t0 / this.hopSec, f1 = (t0 + width * spp) / this.hopSec;
    ctx.imageSmoothingEnabled = true;
    for (const tile of this.tiles) {
      const a = Math.max(f0, tile.f0), b = Math.min(f1, tile.f0 + tile.w);
      if (b <= a) continue;
      const dx = x + (a - f0) * this.hopSec / spp, dw = (b - a) * this.hopSec / spp;
      ctx.drawImage(tile.canvas, a - tile.f0, this.bins - maxBin, b - a, maxBin, dx, y, dw, height);
    }
  }
}
