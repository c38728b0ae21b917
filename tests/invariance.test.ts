// Metamorphic tests: equivalent descriptions of one photo give the same curves (issue 15).
// The transforms that are exact for the engine must give every cable the same status and a
// curve within D/4 of the original's, mapped back: the same harness described from the
// other corner, the photo turned by quarter turns with the spec turned alike (our rule
// `quarter_turn_first`), the photo mirrored with its spec (`mirror_canonical`; not in the
// paper's method, which works on the photo as given), the starts written three ways. Every
// configuration: default and the paper's method, FWP-C and BWP-C; the shared photos when
// present and one synthetic scene of each benchmark group.
// The resampling transforms (scaled by 0.5 and 1.5, JPEG at quality 70) must keep each
// photo's correct count within one cable: they hold for the default FWP-C and BWP-C on the
// synthetic scenes above, and are asserted there; on the shared photos (two white cables
// on a light background) and in the paper's method they do not hold yet, and `npm run
// bench:invariance` measures them (README, "Not yet").

import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { scoreResult } from '../web/src/contract/scoring.ts';
import type { ResultFile } from '../web/src/contract/types.ts';
import { BEST_PIPELINE, estimateHarness, type EngineDeps } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { loadRealPhotos, loadScene } from './bench/run-set.ts';
import { GROUPS, scene } from './bench/set.ts';
import { CONFIGS, diameterPx, differences, EXACT, RESAMPLING, type Case } from './helpers/transforms.ts';

let deps: EngineDeps;
const cases: Case[] = [];
beforeAll(async () => {
  deps = await loadEngine();
  for (const r of loadRealPhotos(deps)) cases.push({ name: r.spec.name, photo: r.photo, spec: r.harness, truth: r.truth });
  const dir = mkdtempSync(join(tmpdir(), 'dlo-invariance-'));
  for (const g of GROUPS) {
    const s = await loadScene(deps, dir, scene(g, 2));
    cases.push({ name: s.spec.name, photo: s.photo, spec: s.harness, truth: s.truth });
  }
}, 120_000);

/** Each case's own result per configuration, estimated once. */
const originals = new Map<string, ResultFile>();
function original(c: Case, cfg: (typeof CONFIGS)[number]): ResultFile {
  const key = `${c.name} ${cfg.name}`;
  if (!originals.has(key)) originals.set(key, estimateHarness(deps, c.photo, c.spec, { algorithm: cfg.algorithm, critique: true, pxPerD: 4, pipeline: cfg.pipeline }).result);
  return originals.get(key)!;
}

describe('equivalent descriptions give the same curves', () => {
  for (const [name, transform] of Object.entries(EXACT))
    it(`${name}: the same status and curves within D/4`, () => {
      const failures: string[] = [];
      for (const c of cases)
        // The paper's method works on the photo as given (`mirror_canonical` is ours).
        for (const cfg of CONFIGS.filter((k) => name !== 'mirrored' || k.pipeline.preprocessing.mirror_canonical)) {
          const t = transform(c);
          const b = estimateHarness(deps, t.photo, t.spec, { algorithm: cfg.algorithm, critique: true, pxPerD: 4, pipeline: cfg.pipeline }).result;
          const diff = differences(original(c, cfg), b, t.back, diameterPx(c.spec) / 4);
          if (diff.length) failures.push(`${c.name} ${cfg.name}: ${diff.join('; ')}`);
        }
      expect(failures).toEqual([]);
    }, 600_000);
});

describe('a resampled photo keeps its correct count within one cable', () => {
  // The paper's method is not asked to hold: it is the paper's (`npm run bench:invariance`).
  const configs = CONFIGS.filter((k) => k.pipeline === BEST_PIPELINE);
  for (const [cfg, [name, transform]] of configs.flatMap((k) => Object.entries(RESAMPLING).map((t) => [k, t] as const)))
    it(`${name}: ${cfg.name}, each synthetic scene`, () => {
      const moved: string[] = [];
      for (const c of cases.filter((k) => !k.name.startsWith('wh1'))) {
        const t = transform(deps, c);
        const b = estimateHarness(deps, t.photo, t.spec, { algorithm: cfg.algorithm, critique: true, pxPerD: 4, pipeline: cfg.pipeline }).result;
        const before = scoreResult(original(c, cfg), c.truth, diameterPx(c.spec)).correct;
        const after = scoreResult(b, t.truth, diameterPx(t.spec)).correct;
        if (Math.abs(after - before) > 1) moved.push(`${c.name}: ${before} → ${after} correct`);
      }
      expect(moved).toEqual([]);
    }, 600_000);
});
