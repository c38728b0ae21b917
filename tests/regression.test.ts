// The regression gate of the synthetic benchmark (issue 3): a fixed handful of scenes across
// the groups, scored against their exact truth. Accuracy must not drop below the floors
// recorded here (the figures measured when they were set; raise them as the engine improves).
// The full set is `npm run bench`, not a test.

import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { BEST_PIPELINE, PAPER_PIPELINE, type EngineDeps, type Refinement } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { estimateAndScore, loadScene, type LoadedScene, type Scored } from './bench/run-set.ts';
import { REGRESSION, scene, wideScene, type SceneSpec } from './bench/set.ts';
import { scoreResult } from '../web/src/contract/scoring.ts';
import type { ResultFile, TruthFile } from '../web/src/contract/types.ts';
import { mmPerPx } from '../web/src/engine/preprocess.ts';

/** Cables strictly correct (contract scoring) over the subset, at 4 px/D. */
const FLOORS: { mode: 'paper' | 'enhanced'; algorithm: 'fwp' | 'bwp'; critique: boolean; floor: number }[] = [
  // The paper's own critique return and travel direction since 2026-12-18 (34 / 35 before).
  { mode: 'paper', algorithm: 'fwp', critique: true, floor: 31 },
  { mode: 'paper', algorithm: 'bwp', critique: true, floor: 37 },
  // 59: `support_check` won back the occluded-00 cable that `deep_shadows` had cost here;
  // 60: `connected_turns` follows a tight bend the turn limit cut; 61: `wider_turns`.
  { mode: 'enhanced', algorithm: 'fwp', critique: true, floor: 61 },
  { mode: 'enhanced', algorithm: 'bwp', critique: true, floor: 62 },
];

let deps: EngineDeps;
let scenes: LoadedScene[];

beforeAll(async () => {
  deps = await loadEngine();
  const dir = mkdtempSync(join(tmpdir(), 'dlo-regression-'));
  scenes = [];
  for (const s of REGRESSION) scenes.push(await loadScene(deps, dir, s));
});

describe('synthetic regression gate', () => {
  for (const f of FLOORS)
    it(`${f.mode} ${f.algorithm.toUpperCase()}${f.critique ? '-C' : ''}: at least ${f.floor} cables correct`, () => {
      let correct = 0;
      let total = 0;
      const perScene: string[] = [];
      for (const sc of scenes) {
        const { score } = estimateAndScore(deps, sc, {
          algorithm: f.algorithm,
          critique: f.critique,
          pxPerD: 4,
          pipeline: f.mode === 'enhanced' ? BEST_PIPELINE : PAPER_PIPELINE,
        });
        correct += score.correct;
        total += score.scored;
        perScene.push(`${sc.spec.name} ${score.correct}/${score.scored}`);
      }
      console.log(`${f.mode} ${f.algorithm}${f.critique ? '-C' : ''}: ${correct}/${total} (${perScene.join(', ')})`);
      expect(correct).toBeGreaterThanOrEqual(f.floor);
    });
});

// The mechanism tests below: one benchmark scene, enhanced BWP-C with some refinements
// switched, and whether a cable came out strictly correct.
const mechanismScene = (spec: SceneSpec) => loadScene(deps, mkdtempSync(join(tmpdir(), `dlo-${spec.name}-`)), spec);
const bwpC = (sc: LoadedScene, switches: Partial<Record<Refinement, boolean>>) =>
  estimateAndScore(deps, sc, { algorithm: 'bwp', critique: true, pxPerD: 4, without: Object.entries(switches).filter(([, on]) => !on).map(([name]) => name) });
const isCorrect = (r: Scored, id: string) => r.score.cables.find((c) => c.id === id)!.correct;

describe('line_assignment', () => {
  it('two cables of one colour that took one line get separate curves, each its own', async () => {
    // Benchmark scene occluded-14: without the rule, c2 takes c6's line and both come out
    // on one curve; c6 is the surer of the two, so c2 is estimated again with c6's curve to
    // avoid. `forward_fallback`, which also mends such pairs (FWP answers for the thief), is
    // off to see this rule alone.
    const sc = await mechanismScene(scene('occluded', 14));
    const D = sc.harness.cable_diameter_mm / mmPerPx(sc.harness);
    const run = (line_assignment: boolean) => bwpC(sc, { line_assignment, forward_fallback: false });
    const shared = (r: Scored) => {
      const [a, b] = ['c2', 'c6'].map((id) => r.result.cables.find((c) => c.id === id)!);
      return scoreResult({ cables: [a!] } as ResultFile, { cables: [{ id: a!.id, polyline: b!.polyline }] } as TruthFile, D).cables[0]!.coverage;
    };
    const before = run(false);
    expect(shared(before)).toBeGreaterThan(0.9);
    expect(isCorrect(before, 'c2')).toBe(false);
    const after = run(true);
    expect(shared(after)).toBeLessThan(0.5);
    expect(isCorrect(after, 'c2')).toBe(true);
    expect(isCorrect(after, 'c6')).toBe(true);
  });
});

describe('assignment_forward', () => {
  it('a cable of a one-colour ribbon whose every BWP curve conflicts is answered by FWP from its start', async () => {
    // Development scene wide3 adjacent-103 (bundles of one colour): c2's BWP curve, and its
    // curve estimated again with the taken curves to avoid, both run on a neighbour's; FWP
    // from c2's start, the last proposal, follows c2.
    const sc = await mechanismScene(wideScene('adjacent', 103, 3));
    const before = bwpC(sc, { assignment_forward: false });
    expect(isCorrect(before, 'c2')).toBe(false);
    const after = bwpC(sc, {});
    expect(after.result.cables.find((c) => c.id === 'c2')!.algorithm).toBe('fwp');
    expect(isCorrect(after, 'c2')).toBe(true);
    // No cable that was right before is wrong now.
    expect(before.score.cables.filter((c) => c.correct && !isCorrect(after, c.id))).toEqual([]);
  });
});

describe('assignment_global', () => {
  it('the surer of two black cables on one stripe gives way, and both get their own', async () => {
    // Development scene wide3 adjacent-117: c1's BWP curve takes c2's stripe and is the surer
    // of the two, so first come by confidence keeps it and c2, told to avoid it, has nowhere
    // to go: both come out on c2's stripe. Assigned as a whole, c1 takes FWP's curve from its
    // start, the one combination in which the two do not conflict.
    const sc = await mechanismScene(wideScene('adjacent', 117, 3));
    const before = bwpC(sc, { assignment_global: false });
    expect(before.result.cables.find((c) => c.id === 'c1')!.shares_curve_with?.map((x) => x.id)).toEqual(['c2']);
    expect(isCorrect(before, 'c1')).toBe(false);
    const after = bwpC(sc, {});
    expect(after.result.cables.filter((c) => c.shares_curve_with)).toEqual([]);
    expect(isCorrect(after, 'c1')).toBe(true);
    expect(isCorrect(after, 'c2')).toBe(true);
    expect(before.score.cables.filter((c) => c.correct && !isCorrect(after, c.id))).toEqual([]);
  });
});

describe('ribbon_lanes', () => {
  it('two touching cables of one colour each keep their own place across the ribbon', async () => {
    // Development scene wide3 adjacent-104: c4 and c5 run touching, one colour, as one wide
    // band in the mask. Without lanes each propagation takes the axis closest to its direction
    // point and slips onto its neighbour's; with them it keeps its fraction across the band.
    const sc = await mechanismScene(wideScene('adjacent', 104, 3));
    const before = bwpC(sc, { ribbon_lanes: false });
    expect(isCorrect(before, 'c4') || isCorrect(before, 'c5')).toBe(false);
    const after = bwpC(sc, {});
    expect(isCorrect(after, 'c4')).toBe(true);
    expect(isCorrect(after, 'c5')).toBe(true);
    expect(before.score.cables.filter((c) => c.correct && !isCorrect(after, c.id))).toEqual([]);
  });
});

describe('shares_curve_with', () => {
  it('two cables of one colour on one curve are flagged with each other, and not once separated', async () => {
    // The scene of the test above: without `line_assignment` c2 and c6 come out on one curve.
    const sc = await mechanismScene(scene('occluded', 14));
    const flags = (r: Scored, id: string) => r.result.cables.find((c) => c.id === id)!.shares_curve_with?.map((s) => s.id) ?? [];
    const before = bwpC(sc, { line_assignment: false, forward_fallback: false });
    expect(flags(before, 'c2')).toEqual(['c6']);
    expect(flags(before, 'c6')).toEqual(['c2']);
    const after = bwpC(sc, { forward_fallback: false });
    expect(after.result.cables.filter((c) => c.shares_curve_with)).toEqual([]);
  });
});

describe('forward_fallback', () => {
  it('a BWP line that misses the start by more than 3 D gives way to FWP from the start', async () => {
    // Benchmark scene occluded-18: BWP's accepted line for c2 ends about 5 D from c2's start
    // (it is a neighbour's); FWP with its critique, from the start, follows c2 itself.
    // `support_check`, which also mends c2 (its first curve runs off its mask), is off to see
    // this rule alone; so are `wider_turns`, with which BWP's own line is c2's, and
    // `line_assignment`, which hands c2 its own line as well.
    const sc = await mechanismScene(scene('occluded', 18));
    const run = (forward_fallback: boolean) => bwpC(sc, { forward_fallback, support_check: false, wider_turns: false, line_assignment: false });
    const before = run(false);
    const b = before.result.cables.find((c) => c.id === 'c2')!;
    const chosen = b.history!.filter((h) => !h.reverted).at(-1)!;
    expect(chosen.start_error!).toBeGreaterThan(3 * 4);
    expect(isCorrect(before, 'c2')).toBe(false);
    const after = run(true);
    const a = after.result.cables.find((c) => c.id === 'c2')!;
    expect(a.algorithm).toBe('fwp');
    // Its verdict is the confidence model's: `uncertain` at 0.77 since the model was refitted
    // with the one-colour bundles of wide3, where answers from the other algorithm are right
    // less often (it was `ok` before).
    expect(a.status).not.toBe('failed');
    expect(isCorrect(after, 'c2')).toBe(true);
    // Cables whose BWP line meets their start are left to BWP.
    expect(after.result.cables.filter((c) => c.algorithm === 'fwp').length).toBeLessThan(after.result.cables.length / 2);
  });
});

describe('support_check', () => {
  it('a curve that runs over unsegmented pixels is estimated again, and the best-supported estimate answers', async () => {
    // Benchmark scene complex-18: c4's accepted BWP line leaves the cable (13 % coverage)
    // over pixels its mask does not have; estimated again from the initial parameters moved
    // by Table 3's A1.2 or A2.2, its curve stays on its mask and on the cable.
    // `connected_turns` and `wider_turns` are off: with them c4's propagation bends onto a
    // same-coloured stroke touching the cable and no start mends it (their cost here); so
    // are `line_assignment` and `ribbon_axes`, which mend c4 as well, and `mirror_canonical`:
    // the case was found on the photo as given, and its mirror image does not show it.
    const sc = await mechanismScene(scene('complex', 18));
    const run = (support_check: boolean) => bwpC(sc, { support_check, connected_turns: false, wider_turns: false, line_assignment: false, mirror_canonical: false, ribbon_axes: false });
    const before = run(false);
    expect(isCorrect(before, 'c4')).toBe(false);
    const after = run(true);
    expect(isCorrect(after, 'c4')).toBe(true);
    const initialThr1 = (r: Scored, id: string) => r.result.cables.find((c) => c.id === id)!.history![0]!.params.thr1;
    expect([51, 72]).toContain(Math.round(initialThr1(after, 'c4')));
    // Well-supported curves keep the paper's initial parameters.
    const kept = after.result.cables.filter((c) => Math.round(initialThr1(after, c.id)) === 60).length;
    expect(kept).toBeGreaterThan(after.result.cables.length / 2);
  });
});
