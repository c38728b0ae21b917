// The authors' own code beside ours, in one run (issue 17's "≥ 1000× the authors' code for
// FWP-C"): their FWP-C (`authors_fwp_c.py`, their supervisor's path from reading the photo
// to the fitted curves) once, and ours — reading and decoding the same file, then FWP-C at
// 4 px/D — before and after it, in default and paper mode; the ratio of their time to our
// median, and each side's cables strictly correct against the photo's truth.
// Their code is not in this project: `--authors DIR` is a checkout of
// github.com/pablomalvido/DLO_shape_estimator_TAU, `--python` a Python with numpy and
// opencv-python (measured with numpy 1.26.4 and opencv-python-headless 4.8.1).
//   npm run bench:authors -- --authors DIR [--python PATH --runs N --photo wh1_pinkblue]

import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { scoreResult } from '../../web/src/contract/scoring.ts';
import type { CableResult, ResultFile } from '../../web/src/contract/types.ts';
import { validateHarnessSpec, validateTruth } from '../../web/src/contract/validate.ts';
import { BEST_PIPELINE, PAPER_PIPELINE, decodePhoto, estimateHarness } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { mmPerPx } from '../../web/src/engine/preprocess.ts';

const { values } = parseArgs({ options: { authors: { type: 'string' }, python: { type: 'string' }, runs: { type: 'string' }, photo: { type: 'string' } } });
const fail = (message: string): never => {
  console.error(`bench:authors: ${message}`);
  process.exit(2);
};
const authors = values.authors ?? fail('--authors DIR is required: a checkout of the authors\' code (TAU_supervisor.py and its modules)');
if (!existsSync(join(authors, 'TAU_supervisor.py'))) fail(`--authors: ${authors} holds no TAU_supervisor.py`);
const runs = Number(values.runs ?? 9);
if (!(Number.isInteger(runs) && runs >= 1)) fail(`--runs: must be a whole number ≥ 1, got ${values.runs}`);
const name = values.photo ?? 'wh1_pinkblue';
const real = join(import.meta.dirname, '..', '..', '..', 'shared', 'data', 'real');
const [specPath, photoPath, truthPath] = ['harness.json', 'jpeg', 'truth.json'].map((ext) => join(real, `${name}.${ext}`));
if (!existsSync(photoPath!)) fail(`--photo: ${photoPath} is not there (the shared real photos are needed)`);

const spec = validateHarnessSpec(JSON.parse(readFileSync(specPath!, 'utf8')));
const truth = validateTruth(JSON.parse(readFileSync(truthPath!, 'utf8')));
const dPx = spec.cable_diameter_mm / mmPerPx(spec);
const strictlyCorrect = (cables: Pick<CableResult, 'id' | 'status' | 'polyline'>[]) =>
  scoreResult({ version: 1, image_size: truth.image_size, mm_per_px: mmPerPx(spec), cables, elapsed_ms: 0 } as ResultFile, truth, dPx).correct;

const deps = await loadEngine();
const modes = [
  { label: 'default', pipeline: BEST_PIPELINE },
  { label: 'paper', pipeline: PAPER_PIPELINE },
];
const ours = (pipeline: typeof BEST_PIPELINE) => {
  const t = performance.now();
  const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(photoPath!)));
  const decoded = performance.now();
  const { result } = estimateHarness(deps, photo, spec, { algorithm: 'fwp', critique: true, pxPerD: 4, pipeline });
  const done = performance.now();
  estimateOnly.get(pipeline === BEST_PIPELINE ? 'default' : 'paper')?.push(done - decoded);
  return { ms: done - t, correct: strictlyCorrect(result.cables) };
};
const times = new Map<string, number[]>(modes.map((m) => [m.label, []]));
const estimateOnly = new Map<string, number[]>(modes.map((m) => [m.label, []]));
const correct = new Map<string, number>();
const cold = ours(BEST_PIPELINE).ms; // the process's first estimate: the engine and opencv.js just started
estimateOnly.get('default')!.length = 0;
const oursRuns = () => {
  for (let i = 0; i < runs; i++)
    for (const m of modes) {
      const r = ours(m.pipeline);
      times.get(m.label)!.push(r.ms);
      correct.set(m.label, r.correct);
    }
};
oursRuns();
console.log(`their FWP-C on ${name} (one run, about a minute)…`);
const python = spawnSync(values.python ?? 'python3', ['-W', 'ignore', join(import.meta.dirname, 'authors_fwp_c.py'), authors, specPath!, photoPath!], { encoding: 'utf8', maxBuffer: 64 << 20 });
if (python.status !== 0) fail(`their code did not run (exit ${python.status}): ${python.stderr.trim().split('\n').slice(-3).join(' | ')}`);
const theirs = JSON.parse(python.stdout.trim().split('\n').pop()!) as { seconds: number; iterations: number; curves: [number, number][][] };
oursRuns();

const theirCables = theirs.curves.map((polyline, k) => ({ id: spec.cables[k]!.id, status: 'ok' as const, polyline }));
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;
console.log(`\nFWP-C on ${name}, 4 px/D, from the file read to the curves; ours: median of ${2 * runs} runs around theirs (${runs} before, ${runs} after)`);
console.log(`${'code'.padEnd(22)} ${'ms'.padStart(10)} ${'× faster'.padStart(9)}  ${'decoded photo to curves, ms'.padStart(28)} ${'× faster'.padStart(9)}  strictly correct`);
const theirMs = theirs.seconds * 1000;
console.log(`${"authors' (Python)".padEnd(22)} ${theirMs.toFixed(0).padStart(10)} ${''.padStart(9)}  ${''.padStart(28)} ${''.padStart(9)}  ${strictlyCorrect(theirCables)} / ${spec.cables.length}  (${theirs.iterations} critique iterations)`);
for (const m of modes) {
  const [ms, est] = [median(times.get(m.label)!), median(estimateOnly.get(m.label)!)];
  console.log(`${`ours, ${m.label}`.padEnd(22)} ${ms.toFixed(1).padStart(10)} ${(theirMs / ms).toFixed(0).padStart(9)}  ${est.toFixed(1).padStart(28)} ${(theirMs / est).toFixed(0).padStart(9)}  ${correct.get(m.label)} / ${spec.cables.length}`);
}
console.log(`${'ours, default, cold'.padEnd(22)} ${cold.toFixed(1).padStart(10)} ${((theirs.seconds * 1000) / cold).toFixed(0).padStart(9)}`);
