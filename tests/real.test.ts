// End to end on the two shared real photos, scored against their ground truth per the
// contract. The folder is not ours to redistribute: when it is absent the test skips.

import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { runOne } from '../web/src/cli/estimate.ts';
import { BEST_PIPELINE, PAPER_PIPELINE, type EngineDeps } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';

const REAL = join(import.meta.dirname, '..', '..', 'shared', 'data', 'real');
const PHOTOS = ['wh1_pinkblue', 'wh1_multicolor'];
const present = PHOTOS.every((p) => existsSync(join(REAL, `${p}.jpeg`)) && existsSync(join(REAL, `${p}.truth.json`)));
if (!present) console.warn(`skipping the real-photo tests: ${REAL} with ${PHOTOS.join(', ')} is not there`);

// Floors: cables correct out of 20 at 4 px/D, as measured (raise them as the engine improves).
// For scale, the authors' code scored the same way: FWP 9, FWP-C 14, BWP 13, BWP-C 11.
// "paper" is the paper's method as published; "enhanced" adds every refinement beyond it.
const FLOORS = [
  // Since 2026-12-18 the paper's method includes its own critique return (the last
  // estimation) and travel direction (two previous points): 9 / 10 / 13 / 11 before.
  { mode: 'paper', algorithm: 'fwp', critique: false, floor: 10 },
  { mode: 'paper', algorithm: 'fwp', critique: true, floor: 15 },
  { mode: 'paper', algorithm: 'bwp', critique: false, floor: 9 },
  { mode: 'paper', algorithm: 'bwp', critique: true, floor: 13 },
  // 12, not 13: `wider_turns` (+26 synthetic FWP cables on scenes 0–79 without critique,
  // +23 with) costs wh1_multicolor c7 without the critique, which mends it.
  { mode: 'enhanced', algorithm: 'fwp', critique: false, floor: 12 },
  // 18 since `assignment_global` (BWP's curve for an unsure FWP cable of a repeated colour).
  { mode: 'enhanced', algorithm: 'fwp', critique: true, floor: 18 },
  // 15, not 16: `ribbon_axes` (held-out wide3 0–39 BWP-C 1241 → 1265) costs wh1_multicolor
  // c4 (blue) without the critique, which mends it. 14 since `assignment_global` with the
  // confidence refitted after it (held-out wide3 BWP-C 1277 → 1288, FWP-C 1237 → 1264): one
  // cable of wh1_multicolor without the critique, all five wrong there `uncertain`.
  { mode: 'enhanced', algorithm: 'bwp', critique: false, floor: 14 },
  // 18 since `BWP_REACH_SHARE` 0.75 sends wh1_multicolor c6 (yellow, lost at 75 % over the
  // red patch) to the critique. Not 19: `deep_shadows` (+20 synthetic cables on scenes 0–39
  // and 60–79) costs wh1_multicolor c1, a black cable beside the red one, uncertain either way.
  { mode: 'enhanced', algorithm: 'bwp', critique: true, floor: 18 },
] as const;

// The authors' code on these photos, scored the same way (issue 2): ours must beat each.
const AUTHORS: Record<string, number> = { fwp: 9, 'fwp-C': 14, bwp: 13, 'bwp-C': 11 };

describe.skipIf(!present)('shared real photos', () => {
  let deps: EngineDeps;
  beforeAll(async () => {
    deps = await loadEngine();
  });

  it.each(FLOORS)('$mode $algorithm critique=$critique: at least $floor of 20 cables correct', ({ mode, algorithm, critique, floor }) => {
    const pipeline = mode === 'enhanced' ? BEST_PIPELINE : PAPER_PIPELINE;
    let correct = 0;
    for (const p of PHOTOS) {
      const r = runOne(deps, join(REAL, `${p}.harness.json`), join(REAL, `${p}.jpeg`), { algorithm, critique, pxPerD: 4, pipeline }, join(REAL, `${p}.truth.json`));
      expect(r.result.image_size).toEqual(p === 'wh1_pinkblue' ? [1600, 1017] : [1280, 922]); // EXIF orientation 8 applied
      correct += r.score!.correct;
    }
    console.log(`real photos, ${mode} ${algorithm}${critique ? '-C' : ''}: ${correct}/20 correct`);
    expect(correct).toBeGreaterThanOrEqual(floor);
    if (mode === 'enhanced') expect(correct).toBeGreaterThan(AUTHORS[`${algorithm}${critique ? '-C' : ''}`]!);
  });

  it('flags the yellow cable that runs onto the other yellow one, and no pair of correct cables', () => {
    // wh1_pinkblue c10 passes under the blue cable to the image border; its curve takes the
    // other yellow cable's path there instead and reports ok. The two curves share ~14 D.
    for (const p of PHOTOS) {
      const r = runOne(deps, join(REAL, `${p}.harness.json`), join(REAL, `${p}.jpeg`), { algorithm: 'bwp', critique: true, pxPerD: 4, pipeline: BEST_PIPELINE }, join(REAL, `${p}.truth.json`));
      const correct = new Map(r.score!.cables.map((c) => [c.id, c.correct]));
      for (const c of r.result.cables)
        for (const s of c.shares_curve_with ?? []) expect(correct.get(c.id) && correct.get(s.id), `${p} ${c.id} and ${s.id} both correct yet flagged`).toBe(false);
      if (p === 'wh1_pinkblue') {
        const c10 = r.result.cables.find((c) => c.id === 'c10')!;
        expect(correct.get('c10')).toBe(false);
        expect(c10.shares_curve_with?.map((s) => s.id)).toEqual(['c6']);
        expect(c10.shares_curve_with![0]!.length_d).toBeGreaterThan(10);
      }
    }
  });
});
