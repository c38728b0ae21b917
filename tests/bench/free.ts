// The free-cable table (issue 16), beside Table 4: cables strictly correct by group, number of
// cables, crossings with other cables, self-crossings and hidden ends; time per cable.
//   npm run bench:free [-- --first 0 --per-group 30 --out DIR --save FILE --no-critique]

import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { BEST_PIPELINE } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { estimateAndScoreFree, freeSet, loadFreeScene } from './free-set.ts';

const { values } = parseArgs({ options: { first: { type: 'string' }, 'per-group': { type: 'string' }, out: { type: 'string' }, save: { type: 'string' }, 'no-critique': { type: 'boolean' } } });
const first = Number(values.first ?? 0);
const perGroup = Number(values['per-group'] ?? 30);
const dir = join(values.out ?? join(import.meta.dirname, '..', '..', 'bench-out'), 'free-scenes');
const deps = await loadEngine();
const tally = new Map<string, [number, number]>();
const count = (key: string, ok: boolean) => {
  const t = tally.get(key) ?? [0, 0];
  tally.set(key, [t[0] + (ok ? 1 : 0), t[1] + 1]);
};
const records: Record<string, unknown>[] = [];
let ms = 0;
let cables = 0;
let okCables = 0;
let okRight = 0;
for (const s of freeSet(perGroup, first)) {
  const sc = await loadFreeScene(deps, dir, s);
  const { result, score } = estimateAndScoreFree(deps, sc, { algorithm: 'fwp', critique: !values['no-critique'], pxPerD: 4, pipeline: BEST_PIPELINE });
  const n = sc.truth.cables.length;
  for (const k of score.cables) {
    const t = sc.truth.cables.find((c) => c.id === k.id) as unknown as { crossings: number; self_crossings: number; end_hidden: boolean; leaves_photo: boolean };
    const band = (v: number) => (v === 0 ? '0' : v <= 2 ? '1–2' : '3 or more');
    for (const key of [
      'all',
      `group: ${s.group}`,
      `cables in the photo: ${n <= 2 ? '1–2' : n <= 5 ? '3–5' : '6–10'}`,
      `crossings with other cables: ${band(t.crossings)}`,
      `self-crossings: ${band(t.self_crossings)}`,
      `end: ${t.end_hidden ? 'hidden under another cable' : t.leaves_photo ? 'leaves the photo' : 'visible'}`,
    ])
      count(key, k.correct);
    if (k.status === 'ok') {
      okCables++;
      if (k.correct) okRight++;
    }
    const c = result.cables.find((r) => r.id === k.id);
    const last = c?.history?.at(-1);
    records.push({ scene: s.name, id: k.id, correct: k.correct, status: k.status, coverage: k.coverage, precision: k.precision, unsupported_share: c?.unsupported_share, iterations: c?.iterations, mp: last?.mp, line_likelihood: last?.line_likelihood, junctions: (c as { junctions?: number } | undefined)?.junctions, ...t });
  }
  ms += result.timings_ms?.cables ?? 0;
  cables += result.cables.length;
}
console.log(`\nfree-cable scenes ${first}–${first + perGroup - 1} of each group, FWP along the tangent${values['no-critique'] ? '' : ' with the critique'}, 4 px/D: cables strictly correct`);
for (const [k, [ok, all]] of [...tally].sort((a, b) => (a[0] === 'all' ? -1 : b[0] === 'all' ? 1 : a[0].localeCompare(b[0]))))
  console.log(`${k.padEnd(44)} ${`${ok}/${all}`.padStart(9)} ${((100 * ok) / all).toFixed(1).padStart(6)} %`);
console.log(`cables reported ok: ${okCables}, right ${okCables ? ((100 * okRight) / okCables).toFixed(1) : '–'} % of the time`);
console.log(`time per cable (propagation, fit, critique; not the per-photo preprocessing): ${(ms / Math.max(1, cables)).toFixed(1)} ms`);
if (values.save) writeFileSync(values.save, JSON.stringify(records));
