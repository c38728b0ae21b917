// Invariance under equivalent descriptions of one photo (issue 15), measured: per transform
// and configuration, the cables whose status or curve (beyond D/4) changed, and the correct
// cables before → after, over the shared photos and synthetic scenes.
//   npm run bench:invariance [-- --first 240 --per-group 3 --out bench-out --only 'mirrored']
// The last figure of each cell: photos whose correct count moved by more than one (the
// issue's bound for the resampling transforms).

import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { scoreResult } from '../../web/src/contract/scoring.ts';
import { estimateHarness } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { CONFIGS, diameterPx, differences, EXACT, RESAMPLING, type Case, type Transformed } from '../helpers/transforms.ts';
import { loadRealPhotos, loadScene } from './run-set.ts';
import { benchmarkSet } from './set.ts';

const { values } = parseArgs({ options: { first: { type: 'string' }, 'per-group': { type: 'string' }, out: { type: 'string' }, only: { type: 'string', multiple: true } } });
const first = Number(values.first ?? 240);
const perGroup = Number(values['per-group'] ?? 3);
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');

const deps = await loadEngine();
const cases: Case[] = loadRealPhotos(deps).map((r) => ({ name: r.spec.name, photo: r.photo, spec: r.harness, truth: r.truth }));
for (const s of benchmarkSet(perGroup, first)) {
  const l = await loadScene(deps, join(outDir, 'scenes'), s);
  cases.push({ name: s.name, photo: l.photo, spec: l.harness, truth: l.truth });
}
console.log(`${cases.length} photos (${cases.filter((c) => c.name.startsWith('wh1')).length} real, synthetic scenes ${first}–${first + perGroup - 1} of each group), 4 px/D`);

const transforms: [string, (c: Case) => Transformed][] = [
  ...Object.entries(EXACT),
  ...Object.entries(RESAMPLING).map(([n, f]) => [n, (c: Case) => f(deps, c)] as [string, (c: Case) => Transformed]),
];
console.log(`${'transform'.padEnd(52)}${CONFIGS.map((c) => c.name.padEnd(32)).join('')}`);
console.log(`${''.padEnd(52)}${CONFIGS.map(() => 'changed  correct before→after, ±2+'.padEnd(32)).join('')}`);
for (const [name, transform] of transforms.filter(([n]) => !values.only || values.only.includes(n))) {
  const cells: string[] = [];
  for (const cfg of CONFIGS) {
    const opts = { algorithm: cfg.algorithm, critique: true, pxPerD: 4, pipeline: cfg.pipeline };
    let changed = 0;
    let cables = 0;
    let before = 0;
    let after = 0;
    let moved = 0;
    for (const c of cases) {
      const a = estimateHarness(deps, c.photo, c.spec, opts).result;
      const t = transform(c);
      const b = estimateHarness(deps, t.photo, t.spec, opts).result;
      changed += differences(a, b, t.back, diameterPx(c.spec) / 4).length;
      cables += a.cables.length;
      const [ka, kb] = [scoreResult(a, c.truth, diameterPx(c.spec)).correct, scoreResult(b, t.truth, diameterPx(t.spec)).correct];
      before += ka;
      after += kb;
      if (Math.abs(ka - kb) > 1) moved++;
    }
    cells.push(`${changed}/${cables}`.padEnd(9) + `${before}→${after}, ${moved}`.padEnd(23));
  }
  console.log(`${name.padEnd(52)}${cells.join('')}`);
}
