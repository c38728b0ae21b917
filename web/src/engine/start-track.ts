// Following free cables' start points in live mode (issue 17; ours, beyond the paper, which
// estimates one photo from the points the operator clicked): `start_tracking`. The matching
// itself is in the core (`wasm-core/src/start_tracking.rs`, which describes it); here the
// spec's cables and the last frame's curves become its requests, and its answers the next
// spec's starts.

import type { CableResult, FreeSpec, Vec2 } from '../contract/types.ts';
import type { CoreModule, Photo } from './driver.ts';

export interface FollowedStart {
  start_px: Vec2;
  /** The direction the cable leaves its start, turned with it; only where the spec gave one. */
  start_dir?: Vec2;
  /** Whether this frame found the cable's end (else the last start was kept). */
  found: boolean;
  /** The template where this frame found it: the last `ok` curve's head, moved with the
   *  cable since; empty before the first frame. */
  head: Vec2[];
}

/** Each free cable's start, by cable id. */
export type FreeStarts = Record<string, FollowedStart>;

/** The annotation's starts: the first frame's. */
export function annotatedStarts(spec: FreeSpec): FreeStarts {
  return Object.fromEntries(spec.cables.map((c) => [c.id, { start_px: c.start_px, ...(c.start_dir ? { start_dir: c.start_dir } : {}), found: true, head: [] }]));
}

/** The annotation with each cable's start where it was followed to. */
export function withStarts(spec: FreeSpec, starts: FreeStarts): FreeSpec {
  return { ...spec, cables: spec.cables.map((c) => (starts[c.id] ? { ...c, start_px: starts[c.id]!.start_px, ...(c.start_dir && starts[c.id]!.start_dir ? { start_dir: starts[c.id]!.start_dir } : {}) } : c)) };
}

/** The cable diameter of `cable` in the photo's pixels. */
function diameterOf(spec: FreeSpec, cable: FreeSpec['cables'][number]): number {
  return cable.diameter_px ?? spec.cable_diameter_px ?? (spec.cable_diameter_mm ?? NaN) / (spec.mm_per_px ?? NaN);
}

/** What the core answers per cable (`start_tracking::FollowedStart`). */
interface CoreFollowed {
  id: string;
  start: Vec2;
  dir: Vec2 | null;
  found: boolean;
  head: Vec2[];
}

/** Every cable of `spec` (the annotation) followed on `frame` from the last frame's curves
 *  (`previous`) and starts (`last`); a cable moves up to `reachD` diameters between two
 *  frames. A cable whose diameter the spec does not give, or one wider than the frame, keeps
 *  its last start. */
export function followStarts(core: Pick<CoreModule, 'follow_starts'>, frame: Photo, spec: FreeSpec, previous: Map<string, Pick<CableResult, 'id' | 'polyline' | 'status'>>, last: FreeStarts, reachD: number): FreeStarts {
  const before = (c: FreeSpec['cables'][number]) => last[c.id] ?? annotatedStarts({ ...spec, cables: [c] })[c.id]!;
  // The core refuses a cable wider than the frame (a spec's widest on a small camera frame).
  const measurable = spec.cables.filter((c) => diameterOf(spec, c) > 0 && diameterOf(spec, c) <= Math.max(frame.width, frame.height));
  const requests = measurable.map((c) => {
    const prior = previous.get(c.id);
    return {
      id: c.id,
      color: c.color_rgb,
      diameter_px: diameterOf(spec, c),
      start: before(c).start_px,
      on_border: c.start_on_border === true,
      ...(prior ? { curve: prior.polyline, curve_ok: prior.status === 'ok' } : {}),
      head: before(c).head,
    };
  });
  const answers = new Map((JSON.parse(core.follow_starts(frame.rgb, frame.width, frame.height, JSON.stringify({ reach_d: reachD, cables: requests }))) as CoreFollowed[]).map((a) => [a.id, a]));
  const out: FreeStarts = {};
  for (const c of spec.cables) {
    const was = before(c);
    const a = answers.get(c.id);
    if (!a || !a.found) out[c.id] = { ...was, head: a?.head ?? was.head, found: false };
    else out[c.id] = { start_px: a.start, ...(c.start_dir && a.dir ? { start_dir: a.dir } : {}), found: true, head: a.head };
  }
  return out;
}
