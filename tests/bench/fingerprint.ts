// Fingerprints of every polyline the engine returns, per configuration, so a refactor can
// show that results are unchanged, polyline for polyline:
//   npm run bench:fingerprint -- [--set classic|wide|wide2|wide3 --per-group N --first K --out bench-out] [--save FILE | --compare FILE]
// Defaults: scenes 0–19 of each group (80 scenes) and the shared real photos when present;
// the full pipeline and the paper's method, FWP-C and BWP-C, at 4 px/D. `--save` writes
// the fingerprints; `--compare` reads a saved file and lists every cable that changed.

import { readFileSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { BEST_PIPELINE, PAPER_PIPELINE, type Algorithm } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { benchmarkSet } from './set.ts';
import { estimateAndScore, loadRealPhotos, loadScene, type LoadedScene } from './run-set.ts';

const { values } = parseArgs({ options: { 'per-group': { type: 'string' }, first: { type: 'string' }, out: { type: 'string' }, save: { type: 'string' }, compare: { type: 'string' }, set: { type: 'string' } } });
const perGroup = Number(values['per-group'] ?? 20);
const first = Number(values.first ?? 0);
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');

const deps = await loadEngine();
const scenes: LoadedScene[] = [];
const set = (values.set ?? 'classic') as Parameters<typeof benchmarkSet>[2];
for (const s of benchmarkSet(perGroup, first, set)) scenes.push(await loadScene(deps, join(outDir, 'scenes'), s));
scenes.push(...loadRealPhotos(deps));

const configs: { name: string; algorithm: Algorithm; pipeline: typeof BEST_PIPELINE }[] = [];
for (const [mode, pipeline] of [['default', BEST_PIPELINE], ['paper', PAPER_PIPELINE]] as const)
  for (const algorithm of ['fwp', 'bwp'] as const) configs.push({ name: `${mode} ${algorithm.toUpperCase()}-C`, algorithm, pipeline });

const prints: Record<string, Record<string, string>> = {};
for (const c of configs) {
  const t0 = performance.now();
  const all = createHash('sha256');
  prints[c.name] = {};
  for (const s of scenes) {
    const { result } = estimateAndScore(deps, s, { algorithm: c.algorithm, critique: true, pxPerD: 4, pipeline: c.pipeline });
    for (const cable of result.cables) {
      const h = createHash('sha256').update(JSON.stringify([cable.status, cable.polyline, cable.algorithm ?? null, cable.shares_curve_with ?? null])).digest('hex').slice(0, 16);
      prints[c.name]![`${s.spec.name}/${cable.id}`] = h;
      all.update(h);
    }
  }
  console.log(`${c.name.padEnd(16)} ${Object.keys(prints[c.name]!).length} cables, fingerprint ${all.digest('hex').slice(0, 16)} (${((performance.now() - t0) / 1000).toFixed(0)} s)`);
}

if (values.save) writeFileSync(values.save, JSON.stringify(prints, null, 1));
if (values.compare) {
  const before = JSON.parse(readFileSync(values.compare, 'utf8')) as typeof prints;
  let changed = 0;
  for (const [config, cables] of Object.entries(prints))
    for (const [cable, h] of Object.entries(cables))
      if (before[config]?.[cable] !== h) {
        changed++;
        console.log(`changed: ${config} ${cable}`);
      }
  console.log(changed ? `${changed} cables changed` : 'every polyline unchanged');
  process.exitCode = changed ? 1 : 0;
}
