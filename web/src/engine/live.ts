// Live mode (issue 17): one frame after another of a harness annotated once. Each frame is
// estimated fast (one iteration per cable, no critique); a cable is "lost" when that curve
// is not ok or when it left the previous frame's curve by more than a cable can move
// between two frames, and only lost cables are estimated again with the full critique. A
// cable that was not ok in the frame before stays lost: it goes straight to the full
// estimation. The previous frame's curves are the priors: they decide which cables need the
// full work. The connector is followed as well (`connector-track.ts`): each frame is
// estimated with the corners where the connector was found, and the priors move with it.
// Free cables' start points are followed the same way (`start-track.ts`). A harness cable
// whose start the frame shows otherwise than the annotated one (a hand over the connector)
// is never `ok` in that frame (`start_visibility`, `connector-track.ts`); nor is a cable
// whose curve runs under something the annotated frame did not have on the bench, a hand
// over the cables (`occluder_check`, `occluders.ts`).
// Not the paper's method (it estimates one photo); our mechanisms `live_tracking`,
// `connector_tracking`, `start_visibility`, `occluder_check` and `start_tracking`.

import { isFreeSpec, type AnySpec, type CableResult, type HarnessSpec, type Vec2 } from '../contract/types.ts';
import { followConnector, hiddenStarts, shiftedSpec, startConnectorTrack, type ConnectorTrack } from './connector-track.ts';
import { annotatedStarts, followStarts, withStarts, type FreeStarts } from './start-track.ts';
import { benchLook, connectorKeepOut, occludedCables, type BenchLook } from './occluders.ts';
import { estimateSpec, type EngineDeps, type EngineKept, type EstimateOptions, type EstimateOutput, type Photo } from './driver.ts';

/** How far (diameters) any point of a cable's curve may move between two frames and still be
 *  the same cable followed the same way; beyond it the fast curve is checked by the full
 *  estimation. At 15 frames per second a cable moved by hand travels a few diameters. */
export const MAX_FRAME_MOTION_D = 3;

export interface TrackedFrame {
  output: EstimateOutput;
  /** Cables estimated again with the critique in this frame. */
  lost: string[];
  /** Cables whose start this frame did not show (`start_visibility`): never `ok` in it. */
  hidden: string[];
  /** Cables whose curve runs under an occluder (`occluder_check`): never `ok` in it. */
  occluded: string[];
  /** The annotated frame's bench (`occluders.ts`), to pass to the next frame; null when the
   *  caller did not pass the last frame's. */
  bench: BenchLook | null;
  /** The connector followed (`connector-track.ts`), to pass to the next frame; null for free
   *  cables, or when the caller did not pass the last frame's. */
  connector: ConnectorTrack | null;
  /** Free cables' starts followed (`start-track.ts`), to pass to the next frame; null for a
   *  harness. */
  starts: FreeStarts | null;
  /** The spec the frame was estimated with: the connector's corners, or the free cables'
   *  starts, where they were found. */
  spec: AnySpec;
}

/** Whether some point of `curve` lies farther than `limit` (px) from every segment of the
 *  polyline `prior`, over the stretch of `curve` the prior covers (both from the start
 *  outward). Each point searches the prior outward from the segment that held the point
 *  before it and stops at the first one within the limit, so a curve that stayed put costs
 *  about one segment per point, not the whole prior (every cable, every frame). */
export function departs(curve: Vec2[], prior: Vec2[], limit: number): boolean {
  if (curve.length === 0 || prior.length < 2) return true;
  const segments = prior.slice(1).map((b, k) => {
    const a = prior[k]!;
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const l2 = dx * dx + dy * dy;
    return { ax: a[0], ay: a[1], dx, dy, inv: l2 > 0 ? 1 / l2 : 0, length: Math.sqrt(l2) };
  });
  const near = (k: number, px: number, py: number) => {
    const s = segments[k]!;
    const [ex, ey] = [px - s.ax, py - s.ay];
    const t = Math.min(1, Math.max(0, (ex * s.dx + ey * s.dy) * s.inv));
    return (ex - t * s.dx) ** 2 + (ey - t * s.dy) ** 2 <= limit * limit;
  };
  const priorLength = segments.reduce((sum, s) => sum + s.length, 0);
  let arc = 0;
  let hint = 0;
  for (let i = 0; i < curve.length; i++) {
    const [px, py] = curve[i]!;
    if (i > 0) arc += Math.sqrt((px - curve[i - 1]![0]) ** 2 + (py - curve[i - 1]![1]) ** 2);
    if (arc > priorLength) break; // beyond the prior's reach: a longer visible cable is not a jump
    let found = -1;
    for (let r = 0; found < 0 && (hint - r >= 0 || hint + r < segments.length); r++) {
      if (hint - r >= 0 && near(hint - r, px, py)) found = hint - r;
      else if (r > 0 && hint + r < segments.length && near(hint + r, px, py)) found = hint + r;
    }
    if (found < 0) return true;
    hint = found;
  }
  return false;
}

/** The cable diameter in the photo's pixels: the working frame's px/D over its scale. */
function diameterPx(out: EstimateOutput): number {
  const { matrix: m, px_per_d } = out.result.frame!;
  return px_per_d / Math.sqrt(Math.abs(m[0] * m[4] - m[1] * m[3]));
}

/** Estimates one frame. `previous` holds the last frame's curves by cable id (none for the
 *  first frame), `connector` the last frame's `TrackedFrame.connector`: the first frame
 *  starts following the connector, and each frame given the last one's follows it. So with
 *  free cables' `starts`: given the last frame's, the starts are followed from there; and
 *  with the `bench`: the first frame takes it, each frame given it is checked against it. */
export function trackFrame(
  deps: EngineDeps,
  frame: Photo,
  spec: AnySpec,
  options: EstimateOptions,
  previous: Map<string, CableResult> | null,
  connector: ConnectorTrack | null = null,
  starts: FreeStarts | null = null,
  bench: BenchLook | null = null,
): TrackedFrame {
  const before = connector?.shift ?? [0, 0];
  const track = previous === null ? startConnectorTrack(deps.cv, frame, spec) : connector && followConnector(deps.cv, frame, connector, spec as HarnessSpec);
  const shift = track?.shift ?? [0, 0];
  const followed = !isFreeSpec(spec) ? null : previous === null ? annotatedStarts(spec) : starts && followStarts(deps.core, frame, spec, previous, starts, MAX_FRAME_MOTION_D);
  const moved = isFreeSpec(spec) ? (followed ? withStarts(spec, followed) : spec) : shiftedSpec(spec, shift);
  // The priors move with the connector.
  const [dx, dy] = [shift[0] - before[0], shift[1] - before[1]];
  const priors =
    previous && (dx !== 0 || dy !== 0)
      ? new Map([...previous].map(([id, c]) => [id, { ...c, polyline: c.polyline.map(([x, y]): Vec2 => [x + dx, y + dy]) }]))
      : previous;
  // The second pass reuses the first's preprocessing of this frame, and its engine's memo.
  const prepared = new Map();
  const kept: EngineKept = {};
  try {
    const { output, lost } = trackWith(deps, frame, moved, { ...options, prepared, kept }, priors);
    // `start_visibility`: a harness cable whose start the frame shows otherwise than the
    // annotated one did. (A free cable whose end the start tracker did not find is not
    // demoted: on the development videos with a hand that gained nothing and cost 3 right
    // cable-frames, `docs/history.md`.)
    const hidden =
      previous !== null && track
        ? hiddenStarts(frame, track, spec as HarnessSpec, output.result.cables)
        : [];
    // `occluder_check`: the connector moves with the harness; its place then and now is left
    // out of the comparison.
    const dPx = diameterPx(output);
    const keepOut = isFreeSpec(spec) ? [] : connectorKeepOut([spec as HarnessSpec, moved as HarnessSpec], dPx);
    const look = previous === null ? benchLook(frame, output.result.cables.map((c) => c.polyline), dPx, keepOut) : bench;
    const occluded = previous !== null && look ? occludedCables(deps.cv, frame, look, output.result.cables, keepOut) : [];
    return { output: withVerdicts(output, hidden, occluded), lost, hidden, occluded, bench: look, connector: track ?? null, starts: followed ?? null, spec: moved };
  } finally {
    kept.engine?.free();
  }
}

/** `output` with the cables of `hidden` marked `start_hidden`, those of `occluded`
 *  `occluded`, and neither `ok`. */
function withVerdicts(output: EstimateOutput, hidden: string[], occluded: string[]): EstimateOutput {
  if (hidden.length === 0 && occluded.length === 0) return output;
  const cables = output.result.cables.map((c) => {
    const [h, o] = [hidden.includes(c.id), occluded.includes(c.id)];
    if (!h && !o) return c;
    return { ...c, ...(h ? { start_hidden: true as const } : {}), ...(o ? { occluded: true as const } : {}), status: c.status === 'ok' ? ('uncertain' as const) : c.status };
  });
  return { ...output, result: { ...output.result, cables } };
}

function trackWith(deps: EngineDeps, frame: Photo, spec: AnySpec, options: EstimateOptions, previous: Map<string, CableResult> | null): Pick<TrackedFrame, 'output' | 'lost'> {
  // A cable the last frame could not make ok goes straight to the full estimation: its fast
  // curve would hardly be ok (held-out videos: as accurate, 10–20 % less time where a cable
  // is lost in every frame).
  const targets = spec.cables.map((c) => c.id).filter((id) => !(spec.exclude ?? []).includes(id));
  const wasLost = options.critique ? targets.filter((id) => previous?.get(id) && previous.get(id)!.status !== 'ok') : [];
  // When every cable was lost, the fast pass has them all (the spec needs one to estimate).
  const straight = wasLost.length < targets.length ? wasLost : [];
  const fast = estimateSpec(deps, frame, straight.length ? ({ ...spec, exclude: [...(spec.exclude ?? []), ...straight] } as AnySpec) : spec, { ...options, critique: false });
  const dPx = diameterPx(fast);
  const lostFast = fast.result.cables.filter((c) => {
    const prior = previous?.get(c.id);
    return c.status !== 'ok' || (prior?.status === 'ok' && departs(c.polyline, prior.polyline, MAX_FRAME_MOTION_D * dPx));
  });
  // In the spec's order, as the status line names them.
  const lostSet = new Set([...straight, ...lostFast.map((c) => c.id)]);
  const lost = targets.filter((id) => lostSet.has(id));
  if (lost.length === 0 || !options.critique) return { output: fast, lost: [] };
  const keep = new Set(lost);
  const others = spec.cables.map((c) => c.id).filter((id) => !keep.has(id));
  const full = estimateSpec(deps, frame, { ...spec, exclude: [...new Set([...(spec.exclude ?? []), ...others])] } as AnySpec, options);
  const again = new Map(full.result.cables.map((c) => [c.id, c]));
  const cables = targets.map((id) => again.get(id) ?? fast.result.cables.find((f) => f.id === id)!);
  const result = { ...fast.result, cables, elapsed_ms: fast.result.elapsed_ms + full.result.elapsed_ms, critique: true };
  return { output: { ...fast, result }, lost };
}
