// Live mode (issue 17): one frame after another of a harness annotated once. Each frame is
// estimated fast (one iteration per cable, no critique); a cable is "lost" when that curve
// is not ok or when it left the previous frame's curve by more than a cable can move
// between two frames, and only lost cables are estimated again with the full critique.
// The previous frame's curves are the priors: they decide which cables need the full work.
// Not the paper's method (it estimates one photo); our mechanism `live_tracking`.

import type { AnySpec, CableResult, Vec2 } from '../contract/types.ts';
import { estimateSpec, type EngineDeps, type EstimateOptions, type EstimateOutput, type Photo } from './driver.ts';

/** How far (diameters) any point of a cable's curve may move between two frames and still be
 *  the same cable followed the same way; beyond it the fast curve is checked by the full
 *  estimation. At 15 frames per second a cable moved by hand travels a few diameters. */
export const MAX_FRAME_MOTION_D = 3;

export interface TrackedFrame {
  output: EstimateOutput;
  /** Cables estimated again with the critique in this frame. */
  lost: string[];
}

/** The largest distance (px) from a point of `curve` to the polyline `prior`, over the
 *  stretch of `curve` the prior covers (both from the start outward). */
export function departure(curve: Vec2[], prior: Vec2[]): number {
  if (curve.length === 0 || prior.length < 2) return Infinity;
  const toSegment = (p: Vec2, a: Vec2, b: Vec2) => {
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const l2 = dx * dx + dy * dy;
    const t = l2 > 0 ? Math.min(1, Math.max(0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2)) : 0;
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  };
  const priorLength = prior.slice(1).reduce((s, q, i) => s + Math.hypot(q[0] - prior[i]![0], q[1] - prior[i]![1]), 0);
  let worst = 0;
  let arc = 0;
  for (let i = 0; i < curve.length; i++) {
    if (i > 0) arc += Math.hypot(curve[i]![0] - curve[i - 1]![0], curve[i]![1] - curve[i - 1]![1]);
    if (arc > priorLength) break; // beyond the prior's reach: a longer visible cable is not a jump
    let d = Infinity;
    for (let k = 1; k < prior.length; k++) d = Math.min(d, toSegment(curve[i]!, prior[k - 1]!, prior[k]!));
    worst = Math.max(worst, d);
  }
  return worst;
}

/** The cable diameter in the photo's pixels: the working frame's px/D over its scale. */
function diameterPx(out: EstimateOutput): number {
  const { matrix: m, px_per_d } = out.result.frame!;
  return px_per_d / Math.sqrt(Math.abs(m[0] * m[4] - m[1] * m[3]));
}

/** Estimates one frame. `previous` holds the last frame's curves by cable id (none for the
 *  first frame). */
export function trackFrame(deps: EngineDeps, frame: Photo, spec: AnySpec, options: EstimateOptions, previous: Map<string, CableResult> | null): TrackedFrame {
  // The second pass reuses the first's preprocessing of this frame.
  const prepared = new Map();
  const fast = estimateSpec(deps, frame, spec, { ...options, critique: false, prepared });
  const dPx = diameterPx(fast);
  const lost = fast.result.cables
    .filter((c) => {
      const prior = previous?.get(c.id);
      return c.status !== 'ok' || (prior?.status === 'ok' && departure(c.polyline, prior.polyline) > MAX_FRAME_MOTION_D * dPx);
    })
    .map((c) => c.id);
  if (lost.length === 0 || !options.critique) return { output: fast, lost: [] };
  const keep = new Set(lost);
  const others = spec.cables.map((c) => c.id).filter((id) => !keep.has(id));
  const full = estimateSpec(deps, frame, { ...spec, exclude: [...new Set([...(spec.exclude ?? []), ...others])] } as AnySpec, { ...options, prepared });
  const again = new Map(full.result.cables.map((c) => [c.id, c]));
  const cables = fast.result.cables.map((c) => again.get(c.id) ?? c);
  const result = { ...fast.result, cables, elapsed_ms: fast.result.elapsed_ms + full.result.elapsed_ms, critique: true };
  return { output: { ...fast, result }, lost };
}
