// A simulated operator for "fix a cable with a click": where a person would click.

import { scoreResult, type ImageScore } from '../../web/src/contract/scoring.ts';
import type { HarnessSpec, ResultFile, TruthFile, Vec2 } from '../../web/src/contract/types.ts';
import { estimateHarness, type EngineDeps, type EstimateOptions, type Photo } from '../../web/src/engine/driver.ts';
import { mmPerPx } from '../../web/src/engine/preprocess.ts';

/** One cable the pipeline got wrong, as the operator meets it: the scene's first result and
 *  score, the diameter, the cable's truth, and a copy of the spec to add clicks to. */
export interface WrongCable {
  id: string;
  d: number;
  base: ResultFile;
  score: ImageScore;
  truth: Vec2[];
  spec: HarnessSpec;
  cable: HarnessSpec['cables'][number];
}

/** Every cable of `scene` that `opts` gets wrong, each with its own copy of the spec. */
export function* wrongCables(deps: EngineDeps, scene: { harness: HarnessSpec; truth: TruthFile; photo: Photo }, opts: EstimateOptions): Generator<WrongCable> {
  const d = scene.harness.cable_diameter_mm / mmPerPx(scene.harness);
  const base = estimateHarness(deps, scene.photo, scene.harness, opts).result;
  const score = scoreResult(base, scene.truth, d);
  for (const cs of score.cables.filter((c) => !c.correct)) {
    const spec: HarnessSpec = structuredClone(scene.harness);
    const truth = scene.truth.cables.find((t) => t.id === cs.id)!.polyline;
    yield { id: cs.id, d, base, score, truth, spec, cable: spec.cables.find((c) => c.id === cs.id)! };
  }
}

export function distanceTo(pl: Vec2[], p: Vec2): number {
  let best = Infinity;
  for (let i = 0; i + 1 < pl.length; i++) {
    const [a, b] = [pl[i]!, pl[i + 1]!];
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const l2 = dx * dx + dy * dy;
    const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2)) : 0;
    best = Math.min(best, Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy));
  }
  return pl.length === 1 ? Math.hypot(p[0] - pl[0]![0], p[1] - pl[0]![1]) : best;
}

/** Where an operator clicks: on the true centreline, 2 D past the first point farther than D
 *  from the estimate (or its farthest point when the estimate is empty). */
export function operatorClick(truth: Vec2[], estimate: Vec2[], d: number): Vec2 | null {
  const i = truth.findIndex((p) => distanceTo(estimate, p) > d);
  if (i < 0) return null;
  let acc = 0;
  for (let k = i + 1; k < truth.length; k++) {
    acc += Math.hypot(truth[k]![0] - truth[k - 1]![0], truth[k]![1] - truth[k - 1]![1]);
    if (acc >= 2 * d) return truth[k]!;
  }
  return truth[truth.length - 1]!;
}

