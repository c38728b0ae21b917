// Ablation of the refinements beyond the paper: every refinement on, then each one off in
// turn, cables strictly correct per configuration on a synthetic set and on the shared
// real photos (when present).
//   npm run bench:ablation [-- --algorithm bwp|fwp --per-group N --first K --out bench-out --only a,b]
// Defaults: BWP-C at 4 px/D on the held-out scenes 5–11 of each group; every refinement
// switched off in turn, or only those `--only` names.

import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { REFINEMENTS, type Algorithm } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { benchmarkSet } from './set.ts';
import { estimateAndScore, loadRealPhotos, loadScene, type LoadedScene } from './run-set.ts';

const { values } = parseArgs({ options: { algorithm: { type: 'string' }, 'per-group': { type: 'string' }, first: { type: 'string' }, out: { type: 'string' }, only: { type: 'string' } } });
const algorithm = (values.algorithm ?? 'bwp') as Algorithm;
if (algorithm !== 'bwp' && algorithm !== 'fwp') throw new Error(`--algorithm must be bwp or fwp, not ${algorithm}`);
const perGroup = Number(values['per-group'] ?? 7);
const first = Number(values.first ?? 5);
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');
const names: readonly string[] = REFINEMENTS;
const only = values.only === undefined ? names : values.only.split(',');
const unknown = only.filter((k) => !names.includes(k));
if (unknown.length) {
  console.error(`--only: unknown refinement ${unknown.join(', ')}; known: ${names.join(', ')}`);
  process.exit(2);
}

const deps = await loadEngine();
const synthetic: LoadedScene[] = [];
for (const s of benchmarkSet(perGroup, first)) synthetic.push(await loadScene(deps, join(outDir, 'scenes'), s));
const real = loadRealPhotos(deps);

const correct = (scenes: LoadedScene[], without: string[]) => {
  let ok = 0;
  let all = 0;
  for (const s of scenes) {
    const { score } = estimateAndScore(deps, s, { algorithm, critique: true, pxPerD: 4, without });
    ok += score.correct;
    all += score.scored;
  }
  return `${ok}/${all}`;
};

const label = `${algorithm.toUpperCase()}-C`;
console.log(`${label} at 4 px/D, cables strictly correct; synthetic scenes ${first}–${first + perGroup - 1} of each group`);
console.log(`${'configuration'.padEnd(34)}${'synthetic'.padEnd(12)}real`);
const configs: [string, string[]][] = [['all refinements', []]];
// Off with one go the levels built on it (`options::Refinement::switch_off`).
for (const k of only) configs.push([`all but ${k}`, [k]]);
for (const [name, without] of configs) {
  console.log(`${name.padEnd(34)}${correct(synthetic, without).padEnd(12)}${real.length ? correct(real, without) : '-'}`);
}
