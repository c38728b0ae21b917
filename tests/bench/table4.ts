// Table 4 reproduced and measured: accuracy ± standard error and time for FWP, FWP-C,
// BWP, BWP-C at 2, 3 and 4 px/D, per group of the synthetic set and on the shared real
// photos (when present), in the paper's method and with our refinements.
//   npm run bench [-- --per-group N --first K --set classic|wide|wide2 --modes paper,enhanced --out bench-out
//                    --free-first K --free-per-group N]
// Beside it, the free-cable table (`free-table.ts`; its held-out scenes 0–29 by default).
// (--first 5 skips the scenes looked at while developing the refinements: a held-out set.)
// Writes bench-out/table4.json and bench-out/report.html (with an overlay of truth and
// estimate for every cable that is not correct).

import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { percentile } from '../../web/src/contract/scoring.ts';
import { BEST_PIPELINE, PAPER_PIPELINE, type Algorithm } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { benchmarkSet, GROUPS } from './set.ts';
import { estimateAndScore, loadRealPhotos, loadScene, type LoadedScene } from './run-set.ts';
import { renderReport, type FailureCrop } from './report.ts';
import { freeTable } from './free-table.ts';

const { values } = parseArgs({ options: { 'per-group': { type: 'string' }, first: { type: 'string' }, modes: { type: 'string' }, set: { type: 'string' }, out: { type: 'string' }, 'px-per-d': { type: 'string' }, 'free-first': { type: 'string' }, 'free-per-group': { type: 'string' } } });
const perGroup = Number(values['per-group'] ?? 6);
const first = Number(values.first ?? 0);
const modes = (values.modes ?? 'paper,enhanced').split(',') as ('paper' | 'enhanced')[];
const pxList = (values['px-per-d'] ?? '2,3,4').split(',').map(Number);
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');
const sceneDir = join(outDir, 'scenes');
mkdirSync(sceneDir, { recursive: true });

const CONFIGS: { label: string; algorithm: Algorithm; critique: boolean }[] = [
  { label: 'FWP', algorithm: 'fwp', critique: false },
  { label: 'FWP-C', algorithm: 'fwp', critique: true },
  { label: 'BWP', algorithm: 'bwp', critique: false },
  { label: 'BWP-C', algorithm: 'bwp', critique: true },
];

const deps = await loadEngine();
const t0 = performance.now();
const scenes: (LoadedScene & { group: string })[] = [];
process.stdout.write(`rendering ${perGroup * GROUPS.length} synthetic scenes into ${sceneDir} `);
const set = values.set === 'wide' || values.set === 'wide2' || values.set === 'wide3' ? values.set : 'classic';
if (values.set !== undefined && values.set !== set) throw new Error(`--set must be classic, wide or wide2, got ${values.set}`);
for (const s of benchmarkSet(perGroup, first, set)) {
  scenes.push({ ...(await loadScene(deps, sceneDir, s)), group: s.group });
  process.stdout.write('.');
}
console.log(` ${((performance.now() - t0) / 1000).toFixed(1)} s`);
for (const r of loadRealPhotos(deps)) scenes.push({ ...r, group: 'real' });

export interface Cell {
  mode: string;
  config: string;
  px_per_d: number;
  group: string;
  images: number;
  accuracy: number;
  se: number;
  cables_correct: number;
  cables: number;
  mean_error_d: number;
  p95_error_d: number;
  ms_median: number;
  ms_per_10_cables: number;
  /** Pairs of cables flagged `shares_curve_with`, those of them where both are correct
   * (a false alarm), and the wrong cables the flags name. */
  shared_pairs: number;
  shared_pairs_both_correct: number;
  wrong_flagged: number;
  /** The verdict: cables reported `ok`, those of them correct, and correct cables not reported `ok`. */
  ok: number;
  ok_correct: number;
  correct_not_ok: number;
}

const cells: Cell[] = [];
const failures: FailureCrop[] = [];
const total = modes.length * CONFIGS.length * pxList.length * scenes.length;
let done = 0;
const tRun = performance.now();
for (const mode of modes)
  for (const c of CONFIGS)
    for (const pxPerD of pxList) {
      const byGroup = new Map<string, { acc: number[]; errs: number[]; ms: number[]; correct: number; cables: number; msPer10: number[]; pairs: number; pairsOk: number; wrongFlagged: number; ok: number; okCorrect: number; correctNotOk: number }>();
      for (const sc of scenes) {
        const r = estimateAndScore(deps, sc, { algorithm: c.algorithm, critique: c.critique, pxPerD, pipeline: mode === 'enhanced' ? BEST_PIPELINE : PAPER_PIPELINE });
        const correct = new Map(r.score.cables.map((k) => [k.id, k.correct]));
        const flagged = r.result.cables.filter((k) => k.shares_curve_with);
        const pairs = flagged.flatMap((k) => k.shares_curve_with!.filter((s) => k.id < s.id).map((s) => [k.id, s.id] as const));
        // A synthetic scene counts in its group and in the whole set; a real photo once.
        for (const g of sc.group === 'real' ? ['real'] : [sc.group, 'synthetic']) {
          const e = byGroup.get(g) ?? { acc: [], errs: [], ms: [], correct: 0, cables: 0, msPer10: [], pairs: 0, pairsOk: 0, wrongFlagged: 0, ok: 0, okCorrect: 0, correctNotOk: 0 };
          for (const k of r.score.cables) {
            const ok = r.result.cables.find((q) => q.id === k.id)?.status === 'ok';
            e.ok += ok ? 1 : 0;
            e.okCorrect += ok && k.correct ? 1 : 0;
            e.correctNotOk += !ok && k.correct ? 1 : 0;
          }
          e.pairs += pairs.length;
          e.pairsOk += pairs.filter(([a, b]) => correct.get(a) && correct.get(b)).length;
          e.wrongFlagged += flagged.filter((k) => correct.get(k.id) === false).length;
          e.acc.push(r.score.accuracy);
          e.errs.push(...r.score.cables.flatMap((k) => k.errors_d));
          e.ms.push(r.result.elapsed_ms);
          e.msPer10.push((r.result.elapsed_ms * 10) / r.result.cables.length);
          e.correct += r.score.correct;
          e.cables += r.score.scored;
          byGroup.set(g, e);
        }
        if (mode === modes.at(-1) && c.label === 'BWP-C' && pxPerD === 4)
          for (const k of r.score.cables.filter((k) => !k.correct))
            failures.push({ scene: sc, cableId: k.id, coverage: k.coverage, precision: k.precision, status: k.status, result: r.result, group: sc.group });
        done++;
        if (done % 10 === 0 || done === total) {
          const el = (performance.now() - tRun) / 1000;
          process.stdout.write(`\r${mode} ${c.label} ${pxPerD} px/D ${sc.spec.name.padEnd(18)} ${done}/${total}, ${Math.round((el / done) * (total - done))} s left   `);
        }
      }
      for (const [group, e] of byGroup) {
        const n = e.acc.length;
        const mean = e.acc.reduce((a, b) => a + b, 0) / n;
        const sd = Math.sqrt(e.acc.reduce((a, b) => a + (b - mean) ** 2, 0) / Math.max(1, n - 1));
        cells.push({
          mode,
          config: c.label,
          px_per_d: pxPerD,
          group,
          images: n,
          accuracy: mean,
          se: sd / Math.sqrt(n),
          cables_correct: e.correct,
          cables: e.cables,
          mean_error_d: e.errs.reduce((a, b) => a + b, 0) / Math.max(1, e.errs.length),
          p95_error_d: percentile(e.errs, 0.95),
          ms_median: percentile(e.ms, 0.5),
          ms_per_10_cables: percentile(e.msPer10, 0.5),
          shared_pairs: e.pairs,
          shared_pairs_both_correct: e.pairsOk,
          wrong_flagged: e.wrongFlagged,
          ok: e.ok,
          ok_correct: e.okCorrect,
          correct_not_ok: e.correctNotOk,
        });
      }
    }
console.log();

// Terminal table: per mode, the paper's layout (accuracy ± SE, time ratio to the fastest), then per group.
const groups = ['synthetic', ...GROUPS, ...(scenes.some((s) => s.group === 'real') ? ['real'] : [])];
for (const mode of modes) {
  const fastest = Math.min(...cells.filter((c) => c.mode === mode && c.group === 'synthetic').map((c) => c.ms_median));
  console.log(`\n== ${mode}: accuracy ± SE (%) over images, median ms per harness (× fastest)`);
  console.log(`${'group'.padEnd(12)} px/D  ${CONFIGS.map((c) => c.label.padEnd(24)).join('')}`);
  for (const g of groups)
    for (const px of pxList) {
      const row = CONFIGS.map((c) => {
        const k = cells.find((x) => x.mode === mode && x.config === c.label && x.px_per_d === px && x.group === g)!;
        const t = g === 'synthetic' ? ` ${k.ms_median.toFixed(0)}ms ×${(k.ms_median / fastest).toFixed(1)}` : '';
        return `${(100 * k.accuracy).toFixed(0).padStart(3)}±${(100 * k.se).toFixed(0).padEnd(2)}${t}`.padEnd(24);
      });
      console.log(`${g.padEnd(12)} ${String(px).padStart(4)}  ${row.join('')}`);
    }
  const at4 = cells.filter((c) => c.mode === mode && c.px_per_d === 4 && c.group === 'synthetic');
  console.log(`centreline error at 4 px/D (synthetic), mean / p95 in D: ${at4.map((c) => `${c.config} ${c.mean_error_d.toFixed(2)} / ${c.p95_error_d.toFixed(2)}`).join(', ')}`);
  console.log(`shared curves at 4 px/D (synthetic), pairs flagged (both correct) / wrong cables flagged of all wrong: ${at4.map((c) => `${c.config} ${c.shared_pairs} (${c.shared_pairs_both_correct}) / ${c.wrong_flagged} of ${c.cables - c.cables_correct}`).join(', ')}`);
  console.log(`the verdict at 4 px/D (synthetic), ok cables correct / right cables not ok: ${at4.map((c) => `${c.config} ${c.ok_correct} of ${c.ok} (${((100 * c.ok_correct) / Math.max(1, c.ok)).toFixed(1)} %) / ${c.correct_not_ok}`).join(', ')}`);
}

const json = { generated: new Date().toISOString(), per_group: perGroup, first_scene: first, node: process.version, scenes: scenes.map((s) => ({ name: s.spec.name, group: s.group, config: s.spec.config })), cells };
// Free cables, beside Table 4 (issue 16): FWP along the tangent, with and without the critique.
const freeRuns = [];
for (const critique of [false, true]) {
  const t = await freeTable(deps, join(outDir, 'free-scenes'), Number(values['free-first'] ?? 0), Number(values['free-per-group'] ?? 30), { critique });
  console.log(`\n== ${t.lines.join('\n')}`);
  freeRuns.push({ critique, correct: t.correct, cables: t.cables, lines: t.lines });
}
writeFileSync(join(outDir, 'table4.json'), JSON.stringify({ ...json, free_cables: freeRuns }, null, 1));
const html = renderReport(deps, json, cells, failures, outDir);
console.log(`\nwrote ${join(outDir, 'table4.json')} and ${html} in ${((performance.now() - t0) / 1000).toFixed(0)} s`);
