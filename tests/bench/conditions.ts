// Accuracy by condition (issue 15): cables strictly correct, split by what the scene or the
// cable was made of (background, occluder, motion blur, JPEG, the corner the spec starts
// from, the cable's colour, whether its colour repeats in the harness).
//   npm run bench:conditions [-- --set wide --first 0 --per-group 40 --algorithm bwp --paper --save FILE]

import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { BEST_PIPELINE, PAPER_PIPELINE, type Algorithm } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { mmPerPx } from '../../web/src/engine/preprocess.ts';
import { estimateAndScore, loadScene } from './run-set.ts';
import { reliabilityLines, type Judged } from './reliability.ts';
import { benchmarkSet } from './set.ts';
import { truthConditions } from './truth-conditions.ts';

const { values } = parseArgs({
  options: { set: { type: 'string' }, first: { type: 'string' }, 'per-group': { type: 'string' }, algorithm: { type: 'string' }, paper: { type: 'boolean' }, out: { type: 'string' }, save: { type: 'string' }, option: { type: 'string', multiple: true } },
});
const set = values.set === 'classic' || values.set === 'wide2' || values.set === 'wide3' || values.set === 'tails' ? values.set : 'wide';
const first = Number(values.first ?? (set === 'wide' ? 0 : 240));
const perGroup = Number(values['per-group'] ?? 40);
const algorithm = (values.algorithm ?? 'bwp') as Algorithm;
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');
const deps = await loadEngine();
// --option stage.option=value (repeatable): the default pipeline with one option changed, to
// measure a change before it becomes the default.
const pipeline = structuredClone(values.paper ? PAPER_PIPELINE : BEST_PIPELINE) as unknown as Record<string, Record<string, unknown>>;
for (const kv of values.option ?? []) {
  const m = /^(\w+)\.(\w+)=(.+)$/.exec(kv);
  if (!m || !pipeline[m[1]!] || !(m[2]! in pipeline[m[1]!]!)) throw new Error(`--option ${kv}: expected stage.option=value of the pipeline's options`);
  pipeline[m[1]!]![m[2]!] = JSON.parse(m[3]!);
}

const tally = new Map<string, [number, number]>();
const count = (key: string, correct: boolean) => {
  const t = tally.get(key) ?? [0, 0];
  tally.set(key, [t[0] + (correct ? 1 : 0), t[1] + 1]);
};
const judged: Judged[] = [];
const records: Record<string, unknown>[] = [];
const crossingBand = (n: number) => (n === 0 ? '0' : n <= 2 ? '1–2' : '3 or more');
let okCables = 0;
let okRight = 0;
for (const s of benchmarkSet(perGroup, first, set)) {
  const sc = await loadScene(deps, join(outDir, 'scenes'), s);
  const { result, score } = estimateAndScore(deps, sc, { algorithm, critique: true, pxPerD: 4, pipeline: pipeline as unknown as typeof BEST_PIPELINE });
  const cfg = s.config as Record<string, unknown>;
  const labels = sc.harness.cables.map((c) => c.label ?? '');
  const fromTruth = truthConditions(sc.truth, sc.harness.cable_diameter_mm / mmPerPx(sc.harness));
  for (const k of score.cables) {
    const label = sc.harness.cables.find((c) => c.id === k.id)?.label ?? '?';
    const keys = [
      `group: ${s.group}`,
      `background: ${String(cfg.background ?? 'homogeneous')}${(cfg.background ?? 'homogeneous') === 'homogeneous' && cfg.background_rgb ? ' (coloured)' : ''}`,
      ...(cfg.occluded_starts ? [`occluder: ${String(cfg.occluder ?? 'clamp')}`] : []),
      `motion blur: ${cfg.motion_blur_px ? 'yes' : 'no'}`,
      `diameters: ${cfg.diameter_spread ? 'mixed' : 'alike'}`,
      `photo: ${s.jpeg ? `JPEG ${s.jpeg < 80 ? '70–79' : '80–95'}` : 'PNG'}`,
      `spec from the ${cfg.from_second_corner ? 'second' : 'first'} corner`,
      `colour: ${label}`,
      `its colour ${labels.filter((l) => l === label).length > 1 ? 'repeats' : 'is unique'}`,
      `crossings: ${crossingBand(fromTruth.get(k.id)?.crossings ?? 0)}`,
      `touching: ${fromTruth.get(k.id)?.touching ?? 'none'}`,
      ...(cfg.free_tails ? [`free tail (loop or U-turn): ${(sc.truth.cables.find((c) => c.id === k.id) as { free_tail?: boolean } | undefined)?.free_tail ? 'yes' : 'no'}`] : []),
      `ends ${result.cables.find((c) => c.id === k.id)?.status ?? 'failed'}`,
    ];
    for (const key of keys) count(key, k.correct);
    const r = result.cables.find((c) => c.id === k.id);
    judged.push({ confidence: r?.confidence ?? 0, correct: k.correct });
    records.push({ scene: s.name, id: k.id, correct: k.correct, status: r?.status ?? 'failed', confidence: r?.confidence ?? 0, ...fromTruth.get(k.id) });
    if (r?.status === 'ok') {
      okCables++;
      okRight += k.correct ? 1 : 0;
    }
  }
}
console.log(`${set} scenes ${first}–${first + perGroup - 1} of each group, ${values.paper ? 'paper' : 'default'} ${algorithm.toUpperCase()}-C, 4 px/D: cables strictly correct`);
for (const [key, [ok, all]] of [...tally].sort(([a], [b]) => a.localeCompare(b))) console.log(`${key.padEnd(40)}${`${ok}/${all}`.padStart(11)}  ${((100 * ok) / all).toFixed(1).padStart(5)} %`);
console.log(`\nthe verdict: ${okCables} of ${judged.length} cables ok (${((100 * okCables) / judged.length).toFixed(1)} %), right ${((100 * okRight) / Math.max(1, okCables)).toFixed(1)} % of the time`);
console.log('confidence calibration:');
for (const l of reliabilityLines(judged)) console.log(l);
// --save FILE: every cable's outcome, to compare two runs cable by cable.
if (values.save) writeFileSync(values.save, JSON.stringify(records));
