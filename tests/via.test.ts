// "Fix a cable with a click" (issue 15, `via_px`): a point the operator clicks on a wrong
// cable is kept in the spec, the cable is estimated again through it, and nothing else
// changes. The simulated operator clicks the true centreline 2 D past the first place the
// curve leaves it (tests/helpers/operator.ts; `npm run bench:clicks` measures it at scale).

import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { scoreResult } from '../web/src/contract/scoring.ts';
import type { HarnessSpec } from '../web/src/contract/types.ts';
import { ContractError } from '../web/src/contract/validate.ts';
import { BEST_PIPELINE, estimateHarness, type EngineDeps } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { insertViaPoint, mmPerPx } from '../web/src/engine/preprocess.ts';
import { loadScene, type LoadedScene } from './bench/run-set.ts';
import { wideScene } from './bench/set.ts';
import { distanceTo, operatorClick, wrongCables } from './helpers/operator.ts';

let deps: EngineDeps;
const scenes: LoadedScene[] = [];
const opts = { algorithm: 'bwp' as const, critique: true, pxPerD: 4, pipeline: BEST_PIPELINE };
beforeAll(async () => {
  deps = await loadEngine();
  const dir = mkdtempSync(join(tmpdir(), 'dlo-via-'));
  // Development scenes (wide set, 100 and up) where the default pipeline gets cables wrong.
  for (const [g, i] of [['complex', 102], ['complex', 103], ['adjacent', 104], ['occluded', 100]] as const) scenes.push(await loadScene(deps, dir, wideScene(g, i)));
}, 120_000);

describe('via_px', () => {
  it('mends wrong cables with at most two clicks each, passes through every click, and leaves the other cables as they were', () => {
    let wrong = 0;
    let mended = 0;
    for (const sc of scenes) {
      for (const cs of wrongCables(deps, sc, opts)) {
        const { d, base, spec, cable, truth } = cs;
        wrong++;
        let r = base;
        for (let click = 0; click < 2; click++) {
          const at = operatorClick(truth, r.cables.find((c) => c.id === cs.id)!.polyline, d);
          if (!at) break;
          cable.via_px = insertViaPoint(spec, cable.via_px ?? [], at, d);
          r = estimateHarness(deps, sc.photo, spec, opts).result;
          const curve = r.cables.find((c) => c.id === cs.id)!.polyline;
          for (const v of cable.via_px) expect(distanceTo(curve, v), `${sc.spec.name} ${cs.id} passes ${JSON.stringify(v)}`).toBeLessThanOrEqual(d / 2 + 1e-6);
          // Only the clicked cable is estimated differently.
          for (const other of base.cables.filter((c) => c.id !== cs.id)) expect(r.cables.find((c) => c.id === other.id)!.polyline).toEqual(other.polyline);
        }
        if (scoreResult(r, sc.truth, d).cables.find((c) => c.id === cs.id)!.correct) mended++;
      }
    }
    console.log(`via_px: ${mended} of ${wrong} wrong cables right after at most two clicks`);
    expect(wrong).toBeGreaterThanOrEqual(5);
    // As measured: 5 of 7 on these scenes when via points came in; 4 of 7 since
    // `mirror_canonical` and `line_assignment` changed which estimates are wrong here; 3 of 6
    // since `assignment_global` gets one of those four right without a click.
    expect(mended).toBeGreaterThanOrEqual(3);
  });

  it('keeps an estimate that already passes through the click', () => {
    const sc = scenes[0]!;
    const d = sc.harness.cable_diameter_mm / mmPerPx(sc.harness);
    const base = estimateHarness(deps, sc.photo, sc.harness, opts).result;
    const right = scoreResult(base, sc.truth, d).cables.find((c) => c.correct)!;
    const spec: HarnessSpec = structuredClone(sc.harness);
    const curve = base.cables.find((c) => c.id === right.id)!.polyline;
    spec.cables.find((c) => c.id === right.id)!.via_px = [curve[Math.floor(curve.length / 2)]!];
    const again = estimateHarness(deps, sc.photo, spec, opts).result;
    expect(again.cables.map((c) => [c.id, c.status, c.polyline])).toEqual(base.cables.map((c) => [c.id, c.status, c.polyline]));
  });

  it('refuses points off the photo or listed out of order, naming the field', () => {
    const sc = scenes[0]!;
    const spec: HarnessSpec = structuredClone(sc.harness);
    const truth = sc.truth.cables[0]!.polyline;
    spec.cables.find((c) => c.id === sc.truth.cables[0]!.id)!.via_px = [truth[truth.length - 2]!, truth[2]!];
    const i = spec.cables.findIndex((c) => c.id === sc.truth.cables[0]!.id);
    expect(() => estimateHarness(deps, sc.photo, spec, opts)).toThrow(new ContractError(`cables[${i}].via_px[1]`, 'is no farther from the connector than via_px[0]: list the points in the order the cable passes them from its start'));
    spec.cables[i]!.via_px = [[-5, 10]];
    expect(() => estimateHarness(deps, sc.photo, spec, opts)).toThrow(/cables\[\d+\]\.via_px\[0\]: \(-5, 10\) is outside/);
  });
});
