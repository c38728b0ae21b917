// "Fix a cable with a click" (issue 15), measured with a simulated operator: for every cable
// the default pipeline gets wrong, click the true centreline 2 D past the first place the
// curve leaves it (`via_px`), estimate again, up to three clicks. Reports how many wrong
// cables each click fixes, whether any other cable changed, and the time of a re-estimate.
//   npm run bench:clicks [-- --set wide --first 100 --per-group 10 --algorithm bwp]

import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { scoreResult } from '../../web/src/contract/scoring.ts';
import type { HarnessSpec, TruthFile } from '../../web/src/contract/types.ts';
import { BEST_PIPELINE, estimateHarness, type Algorithm, type EngineDeps, type Photo } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { insertViaPoint } from '../../web/src/engine/preprocess.ts';
import { loadRealPhotos, loadScene } from './run-set.ts';
import { operatorClick, wrongCables } from '../helpers/operator.ts';
import { benchmarkSet } from './set.ts';

const { values } = parseArgs({
  options: { set: { type: 'string' }, first: { type: 'string' }, 'per-group': { type: 'string' }, algorithm: { type: 'string' }, out: { type: 'string' } },
});
const set = values.set === 'classic' || values.set === 'wide2' || values.set === 'wide3' ? values.set : 'wide';
const first = Number(values.first ?? 100);
const perGroup = Number(values['per-group'] ?? 10);
const algorithm = (values.algorithm ?? 'bwp') as Algorithm;
const outDir = values.out ?? join(import.meta.dirname, '..', '..', 'bench-out');
const MAX_CLICKS = 3;

async function main() {
  const deps: EngineDeps = await loadEngine();
  const scenes: { name: string; harness: HarnessSpec; truth: TruthFile; photo: Photo }[] = [
    ...loadRealPhotos(deps).map((s) => ({ ...s, name: s.spec.name })),
  ];
  for (const s of benchmarkSet(perGroup, first, set)) scenes.push({ ...(await loadScene(deps, join(outDir, 'scenes'), s)), name: s.name });
  const opts = { algorithm, critique: true, pxPerD: 4, pipeline: BEST_PIPELINE };
  let wrong = 0;
  let othersChanged = 0;
  let okWrongAfter = 0;
  const fixedAfter = new Array<number>(MAX_CLICKS + 1).fill(0);
  const times: number[] = [];
  for (const sc of scenes) {
    for (const cs of wrongCables(deps, sc, opts)) {
      const { d, base, score, truth, spec, cable } = cs;
      wrong++;
      let curve = base.cables.find((c) => c.id === cs.id)?.polyline ?? [];
      for (let click = 1; click <= MAX_CLICKS; click++) {
        const at = operatorClick(truth, curve, d);
        if (!at) break;
        cable.via_px = insertViaPoint(spec, cable.via_px ?? [], at, d);
        let r;
        try {
          const t0 = performance.now();
          r = estimateHarness(deps, sc.photo, spec, opts).result;
          times.push(performance.now() - t0);
        } catch (e) {
          console.log(`${sc.name} ${cs.id}: click ${click} refused: ${(e as Error).message}`);
          break;
        }
        const again = scoreResult(r, sc.truth, d);
        const mine = again.cables.find((c) => c.id === cs.id)!;
        curve = r.cables.find((c) => c.id === cs.id)!.polyline;
        if (click === 1)
          othersChanged += again.cables.filter((c) => c.id !== cs.id && c.correct !== score.cables.find((o) => o.id === c.id)!.correct).length;
        if (process.env.CLICKS_VERBOSE) console.log(`${sc.name} ${cs.id} click ${click}: coverage ${mine.coverage.toFixed(2)} precision ${mine.precision.toFixed(2)} ${r.cables.find((c) => c.id === cs.id)!.status}`);
        if (mine.correct) {
          fixedAfter[click]!++;
          break;
        }
        if (click === MAX_CLICKS && r.cables.find((c) => c.id === cs.id)!.status === 'ok') okWrongAfter++;
      }
    }
  }
  const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)] ?? NaN;
  let cum = 0;
  console.log(`${scenes.length} photos (real + ${set} ${first}–${first + perGroup - 1} of each group), default ${algorithm.toUpperCase()}-C, 4 px/D: ${wrong} cables wrong`);
  for (let k = 1; k <= MAX_CLICKS; k++) console.log(`  right after ${k} click${k > 1 ? 's' : ''}: ${(cum += fixedAfter[k]!)} of ${wrong}`);
  console.log(`  still wrong after ${MAX_CLICKS} clicks and reported ok: ${okWrongAfter}`);
  console.log(`  other cables whose correctness changed after the first click: ${othersChanged}`);
  console.log(`  re-estimate of the harness: median ${median(times).toFixed(0)} ms over ${times.length} runs`);
}

await main();
