// Fits `confidence`'s logistic model (wasm-core/src/pipeline/confidence.rs, `WEIGHTS`) on
// development scenes only: the wide and wide3 sets from scene 100 on, FWP-C and BWP-C,
// default pipeline.
// Prints the weights as Rust and the fit's reliability table on the scenes it was fitted on
// (the held-out calibration is `npm run bench:conditions`).
//   npm run bench:calibrate [-- --first 100 --per-group 15 --sets wide,wide3]

import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { scoreResult } from '../../web/src/contract/scoring.ts';
import { BEST_PIPELINE, estimateHarness, type Algorithm } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { mmPerPx } from '../../web/src/engine/preprocess.ts';
import { reliabilityLines } from './reliability.ts';
import { loadScene } from './run-set.ts';
import { benchmarkSet } from './set.ts';

const { values } = parseArgs({ options: { first: { type: 'string' }, 'per-group': { type: 'string' }, out: { type: 'string' }, ridge: { type: 'string' }, refit: { type: 'boolean' }, sets: { type: 'string' } } });
const sets = (values.sets ?? 'wide,wide3').split(',') as ('wide' | 'wide3')[];
const first = Number(values.first ?? 100);
if (first < 100) throw new Error('--first must be 100 or more: scenes below 100 are the held-out set');
const perGroup = Number(values['per-group'] ?? 15);
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');
const deps = await loadEngine();

let xs: number[][] = [];
let ys: number[] = [];
let names: string[] = [];
// The evidence gathered, kept so that `--refit` fits again without estimating again.
const samplesPath = join(outDir, `calibration-${sets.join('+')}-${first}-${perGroup}.json`);
if (values.refit && existsSync(samplesPath)) ({ xs, ys, names } = JSON.parse(readFileSync(samplesPath, 'utf8')));
else for (const s of sets.flatMap((set) => benchmarkSet(perGroup, first, set))) {
  const sc = await loadScene(deps, join(outDir, 'scenes'), s);
  const d = sc.harness.cable_diameter_mm / mmPerPx(sc.harness);
  for (const algorithm of ['bwp', 'fwp'] as Algorithm[]) {
    const { result, evidence } = estimateHarness(deps, sc.photo, sc.harness, { algorithm, critique: true, pxPerD: 4, pipeline: BEST_PIPELINE });
    names = evidence.names;
    for (const c of scoreResult(result, sc.truth, d).cables) {
      const ev = evidence.cables[c.id];
      if (!ev) continue; // failed outright: confidence 0
      xs.push([1, ...ev]);
      ys.push(c.correct ? 1 : 0);
    }
  }
}

/** Logistic regression by Newton's method with a small ridge (not on the intercept). */
function fitLogistic(x: number[][], y: number[], ridge = 1e-2, rounds = 50): number[] {
  const k = x[0]!.length;
  let w = new Array<number>(k).fill(0);
  for (let r = 0; r < rounds; r++) {
    const g = new Array<number>(k).fill(0);
    const h = Array.from({ length: k }, () => new Array<number>(k).fill(0));
    x.forEach((xi, i) => {
      const p = 1 / (1 + Math.exp(-xi.reduce((a, v, j) => a + v * w[j]!, 0)));
      for (let a = 0; a < k; a++) {
        g[a]! += (p - y[i]!) * xi[a]!;
        for (let b = 0; b < k; b++) h[a]![b]! += p * (1 - p) * xi[a]! * xi[b]!;
      }
    });
    for (let a = 1; a < k; a++) {
      g[a]! += ridge * x.length * w[a]!;
      h[a]![a]! += ridge * x.length;
    }
    for (let a = 0; a < k; a++) h[a]![a]! += 1e-9;
    const step = solve(h, g);
    w = w.map((v, j) => v - step[j]!);
    if (Math.max(...step.map(Math.abs)) < 1e-9) break;
  }
  return w;
}

/** Gaussian elimination with partial pivoting. */
function solve(a: number[][], b: number[]): number[] {
  const n = b.length;
  const m = a.map((row, i) => [...row, b[i]!]);
  for (let c = 0; c < n; c++) {
    let p = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(m[r]![c]!) > Math.abs(m[p]![c]!)) p = r;
    [m[c], m[p]] = [m[p]!, m[c]!];
    for (let r = c + 1; r < n; r++) {
      const f = m[r]![c]! / m[c]![c]!;
      for (let k = c; k <= n; k++) m[r]![k]! -= f * m[c]![k]!;
    }
  }
  const out = new Array<number>(n).fill(0);
  for (let r = n - 1; r >= 0; r--) out[r] = (m[r]![n]! - m[r]!.slice(r + 1, n).reduce((a, v, j) => a + v * out[r + 1 + j]!, 0)) / m[r]![r]!;
  return out;
}

writeFileSync(samplesPath, JSON.stringify({ xs, ys, names }));
// The ridge by five-fold cross-validation (log loss), like the paper's polynomial order.
const logLoss = (w: number[], idx: number[]) =>
  idx.reduce((a, i) => {
    const p = Math.min(1 - 1e-9, Math.max(1e-9, 1 / (1 + Math.exp(-xs[i]!.reduce((s, v, j) => s + v * w[j]!, 0)))));
    return a - (ys[i] ? Math.log(p) : Math.log(1 - p));
  }, 0) / idx.length;
const RIDGES = [1e-5, 1e-4, 1e-3, 1e-2];
const cv = RIDGES.map((r) => {
  let loss = 0;
  for (let f = 0; f < 5; f++) {
    const train = xs.map((_, i) => i).filter((i) => i % 5 !== f);
    const test = xs.map((_, i) => i).filter((i) => i % 5 === f);
    loss += logLoss(fitLogistic(train.map((i) => xs[i]!), train.map((i) => ys[i]!), r), test) / 5;
  }
  return loss;
});
const ridge = values.ridge !== undefined ? Number(values.ridge) : RIDGES[cv.indexOf(Math.min(...cv))]!;
console.log(`ridge ${ridge} (five-fold log loss: ${RIDGES.map((r, i) => `${r} → ${cv[i]!.toFixed(4)}`).join(', ')})`);
const w = fitLogistic(xs, ys, ridge);
console.log(`fitted on ${xs.length} cables (${sets.join(' and ')} ${first}–${first + perGroup - 1} of each group, FWP-C and BWP-C): ${ys.filter(Boolean).length} correct`);
console.log(`// ${['intercept', ...names].join(', ')}`);
console.log(`pub const WEIGHTS: [f64; ${w.length}] = [${w.map((v) => v.toFixed(3)).join(', ')}];`);
const judged = xs.map((x, i) => ({ confidence: 1 / (1 + Math.exp(-x.reduce((a, v, j) => a + v * w[j]!, 0))), correct: ys[i] === 1 }));
for (const l of reliabilityLines(judged)) console.log(l);
// The verdict's threshold (`OK_CONFIDENCE`): per 0.05 step, how many cables would be `ok`
// and how often those are right.
for (let t = 0.5; t < 0.999; t += 0.05) {
  const ok = judged.filter((j) => j.confidence >= t);
  const right = ok.filter((j) => j.correct).length;
  console.log(`confidence ≥ ${t.toFixed(2)}: ${ok.length} ok (${((100 * ok.length) / judged.length).toFixed(1)} %), right ${((100 * right) / Math.max(1, ok.length)).toFixed(1)} %`);
}
