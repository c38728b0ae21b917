// Following free cables' start points in live mode (issue 17; ours, beyond the paper, which
// estimates one photo from the points the operator clicked): `start_tracking`.
// A loose cable moved on the bench takes its end with it, and a start point left where it
// was annotated is then off the cable, or in its middle. For each free cable, on each frame
// after the first:
// 1. The head of the last frame's curve, `START_HEAD_D` diameters from its start, is the
//    template when the critique called that curve `ok`; otherwise the last template, moved
//    with the cable. For a tip (not a border start) so are `START_BEYOND_D` points past the
//    tip along the head's direction, where the cable must not be.
// 2. The head is turned about its start (within ±`START_TURN_DEG`) and shifted (within the
//    `MAX_FRAME_MOTION_D` a cable moves between two frames, `live.ts`) over the new frame, coarse to
//    fine; each place scores the mean likeness along the head (nearer the cable's colour than
//    the bench's beside it), less that just past its edges and past the tip. The edges centre
//    the head on the cable; the tip pins its slide along the cable.
// 3. The best place moves the start and turns its direction (when the spec gives one); a
//    border start is only looked for along its side of the photo (the cable comes in there). A
//    head that finds less than `START_MIN_LIKENESS` of its colour is not the cable: the last
//    start stays, and the frame says so.

import type { CableResult, FreeSpec, Vec2 } from '../contract/types.ts';
import type { Photo } from './driver.ts';

/** The head of the last curve matched, in diameters from its start. */
export const START_HEAD_D = 8;
/** Points past the tip that must not show the cable's colour, diameters (a cable's round end
 *  reaches D/2 past its centreline's end). */
export const START_BEYOND_D = [0.5, 1, 1.5];
/** The farthest a cable's end turns between two frames, and the step tried, degrees. */
export const START_TURN_DEG = 8;
export const START_TURN_STEP_DEG = 2;
/** Where the bench beside the head is sampled, diameters from its centreline: past the
 *  cable's edge (D/2) and its shadow. */
export const START_SIDE_D = 1.5;
/** The edges sampled to centre the head, diameters from it: just past the cable's D/2. */
export const START_EDGE_D = 0.75;
/** What a place's score loses per diameter it lies from the last frame's: among places that
 *  fit alike the nearest wins (at `MAX_FRAME_MOTION_D`, about two head points' worth of
 *  likeness; 0.02–0.2 measured alike on the development videos, within their noise). */
export const START_MOTION_COST = 0.05;
/** The least mean likeness along the head that is the cable (−1 to 1, `likeness`). */
export const START_MIN_LIKENESS = 0.3;

export interface FollowedStart {
  start_px: Vec2;
  /** The direction the cable leaves its start, turned with it; only where the spec gave one. */
  start_dir?: Vec2;
  /** Whether this frame found the cable's end (else the last start was kept). */
  found: boolean;
  /** The template (step 1) where this frame found it: the last `ok` curve's head, moved with
   *  the cable since; empty before the first frame. */
  head: Vec2[];
}

/** Each free cable's start, by cable id. */
export type FreeStarts = Record<string, FollowedStart>;

/** The annotation's starts: the first frame's. */
export function annotatedStarts(spec: FreeSpec): FreeStarts {
  return Object.fromEntries(spec.cables.map((c) => [c.id, { start_px: c.start_px, ...(c.start_dir ? { start_dir: c.start_dir } : {}), found: true, head: [] }]));
}

/** Step 3's spec: the annotation with each cable's start where it was followed to. */
export function withStarts(spec: FreeSpec, starts: FreeStarts): FreeSpec {
  return { ...spec, cables: spec.cables.map((c) => (starts[c.id] ? { ...c, start_px: starts[c.id]!.start_px, ...(c.start_dir && starts[c.id]!.start_dir ? { start_dir: starts[c.id]!.start_dir } : {}) } : c)) };
}

/** The cable diameter of `cable` in the photo's pixels. */
function diameterOf(spec: FreeSpec, cable: FreeSpec['cables'][number]): number {
  return cable.diameter_px ?? spec.cable_diameter_px ?? (spec.cable_diameter_mm ?? NaN) / (spec.mm_per_px ?? NaN);
}

/** `polyline` resampled every `step` px of arc from its start, up to `length` px. */
function head(polyline: Vec2[], step: number, length: number): Vec2[] {
  const out: Vec2[] = polyline.length ? [polyline[0]!] : [];
  let [arc, next] = [0, step];
  for (let i = 1; i < polyline.length && next <= length; i++) {
    const [a, b] = [polyline[i - 1]!, polyline[i]!];
    const l = Math.hypot(b[0] - a[0], b[1] - a[1]);
    while (next <= arc + l && next <= length) {
      const t = (next - arc) / l;
      out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
      next += step;
    }
    arc += l;
  }
  return out;
}

/** Steps 1–3 for every cable of `spec` (the annotation) on `frame`, from the last frame's
 *  curves (`previous`) and starts (`last`); a cable moves up to `reachD` diameters between
 *  two frames. */
export function followStarts(frame: Photo, spec: FreeSpec, previous: Map<string, Pick<CableResult, 'id' | 'polyline' | 'status'>>, last: FreeStarts, reachD: number): FreeStarts {
  const out: FreeStarts = {};
  for (const c of spec.cables) {
    const before = last[c.id] ?? annotatedStarts({ ...spec, cables: [c] })[c.id]!;
    const d = diameterOf(spec, c);
    // The template: the last curve's head where the critique vouched for it (or where there is
    // no template yet), else the last template, moved with the cable. A wrong curve's head
    // would lead the start off the cable, frame after frame.
    const prior = previous.get(c.id);
    const fresh = prior && (prior.status === 'ok' || before.head.length === 0) ? head(prior.polyline, d / 2, START_HEAD_D * d) : [];
    const points = fresh.length >= 5 ? fresh : before.head;
    const side = c.start_on_border ? borderSide(frame, before.start_px) : null;
    const moved = d > 0 && points.length >= 5 ? matchHead(frame, points, c.color_rgb, d, reachD, side) : null;
    if (!moved) {
      out[c.id] = { ...before, head: points, found: false };
      continue;
    }
    out[c.id] = { start_px: moved.start, ...(c.start_dir ? { start_dir: moved.dir } : {}), found: true, head: moved.head };
  }
  return out;
}

/** Step 2: the best turn (about `points[0]`) and shift of `points` over `frame`. Null when
 *  no place is like enough to the cable. */
function matchHead(frame: Photo, points: Vec2[], colour: [number, number, number], d: number, reachD: number, side: Side | null): { start: Vec2; dir: Vec2; head: Vec2[] } | null {
  const tip = side === null;
  const [w, h, rgb] = [frame.width, frame.height, frame.rgb];
  const pixel = (x: number, y: number): [number, number, number] | null => {
    const [xi, yi] = [Math.round(x), Math.round(y)];
    if (xi < 0 || yi < 0 || xi >= w || yi >= h) return null;
    const k = 3 * (yi * w + xi);
    return [rgb[k]!, rgb[k + 1]!, rgb[k + 2]!];
  };
  const background = localBackground(points, d, pixel);
  const o = points[0]!;
  const far = points[Math.min(points.length - 1, 4)]!;
  const l = Math.hypot(far[0] - o[0], far[1] - o[1]) || 1;
  const dir: Vec2 = [(far[0] - o[0]) / l, (far[1] - o[1]) / l];
  const beyond: Vec2[] = tip ? START_BEYOND_D.map((b) => [o[0] - b * d * dir[0], o[1] - b * d * dir[1]]) : [];
  // A tip's own pixel is half cable, half bench: left out, so that neither side pulls. The
  // head then fits slid out by up to D/2 (the nearest such place wins, `moving`): a tip is
  // found to within half a diameter.
  const inside: Vec2[] = tip ? points.slice(1) : points;
  // Just past either edge of the head: off the cable, so that the head is centred on it (on
  // it alone, a cable's pixels are all alike and the head may sit on a flank).
  const edges: Vec2[] = [];
  for (let i = 0; i + 1 < points.length; i++) {
    const [a, b] = [points[i]!, points[i + 1]!];
    const n = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
    for (const sign of [-1, 1]) edges.push([a[0] - (sign * START_EDGE_D * d * (b[1] - a[1])) / n, a[1] + (sign * START_EDGE_D * d * (b[0] - a[0])) / n]);
  }
  // Every place is a whole-pixel shift of the template from where it was: the likeness of
  // each pixel of the box the places reach is measured once, a place's points are offsets
  // into it. A pixel's likeness is to the cable against the bench beside it: +1 the cable's
  // colour, −1 the bench's, 0 as far from both (a white cable on a light grey bench is as
  // clear as a red one on it).
  const reach = Math.ceil(reachD * d);
  const coarse = Math.max(1, Math.round(d / 3));
  // The template turned by each angle about its start, in whole pixels.
  const turned: { on: Vec2[]; edges: Vec2[]; beyond: Vec2[]; dir: Vec2; angle: number }[] = [];
  for (let a = -START_TURN_DEG; a <= START_TURN_DEG + 1e-9; a += START_TURN_STEP_DEG) {
    const [s, co] = [Math.sin((a * Math.PI) / 180), Math.cos((a * Math.PI) / 180)];
    const at = (ps: Vec2[]) => ps.map((p): Vec2 => [Math.round(o[0] + co * (p[0] - o[0]) - s * (p[1] - o[1])), Math.round(o[1] + s * (p[0] - o[0]) + co * (p[1] - o[1]))]);
    turned.push({ on: at(inside), edges: at(edges), beyond: at(beyond), dir: [co * dir[0] - s * dir[1], s * dir[0] + co * dir[1]], angle: (a * Math.PI) / 180 });
  }
  // The box every place reaches: the turned templates' points, shifted up to the reach.
  const all = turned.flatMap((t) => [...t.on, ...t.edges, ...t.beyond]);
  const margin = reach + coarse + 1;
  const [x0, y0] = [Math.min(...all.map((p) => p[0])) - margin, Math.min(...all.map((p) => p[1])) - margin];
  const [bw, bh] = [Math.max(...all.map((p) => p[0])) + margin - x0 + 1, Math.max(...all.map((p) => p[1])) + margin - y0 + 1];
  const map = new Float32Array(bw * bh);
  const [cr, cg, cb] = colour;
  const [br, bg, bb] = background;
  for (let y = Math.max(0, y0); y < Math.min(h, y0 + bh); y++)
    for (let x = Math.max(0, x0); x < Math.min(w, x0 + bw); x++) {
      const k = 3 * (y * w + x);
      const r = rgb[k]!;
      const g = rgb[k + 1]!;
      const b = rgb[k + 2]!;
      const on = Math.sqrt((r - cr) * (r - cr) + (g - cg) * (g - cg) + (b - cb) * (b - cb));
      const off = Math.sqrt((r - br) * (r - br) + (g - bg) * (g - bg) + (b - bb) * (b - bb));
      map[(y - y0) * bw + (x - x0)] = (off - on) / (off + on + 1e-9);
    }
  // Each turn's points as offsets into the box; a place adds its shift.
  type Turned = { on: Int32Array; edges: Int32Array; beyond: Int32Array; dir: Vec2; angle: number };
  const index = (ps: Vec2[]) => Int32Array.from(ps, (p) => (p[1] - y0) * bw + (p[0] - x0));
  const turns: Turned[] = turned.map((t) => ({ on: index(t.on), edges: index(t.edges), beyond: index(t.beyond), dir: t.dir, angle: t.angle }));
  const span = bw;
  const mean = (offsets: Int32Array, shift: number) => {
    let sum = 0;
    for (let i = 0; i < offsets.length; i++) sum += map[offsets[i]! + shift]!;
    return offsets.length ? sum / offsets.length : 0;
  };
  // The cable along the head, the bench at its edges and past its tip, weighed alike.
  const score = (t: Turned, shift: number): number => mean(t.on, shift) - (tip ? (mean(t.edges, shift) + mean(t.beyond, shift)) / 2 : mean(t.edges, shift));
  // Of places that fit alike, the nearest wins: a cable's round end fits the head slid out
  // by up to D/2, and so does a straight stretch slid along itself.
  const moving = (dx: number, dy: number) => (START_MOTION_COST * Math.sqrt(dx * dx + dy * dy)) / d;
  // Coarse over the whole reach and every turn, then every pixel and the neighbouring turns
  // around the best coarse place.
  let best = { s: -Infinity, k: 0, dx: 0, dy: 0 };
  // A border start only slides along its side.
  const [rx, ry] = side === null ? [reach, reach] : side.vertical ? [0, reach] : [reach, 0];
  turns.forEach((t, k) => {
    for (let dy = -ry; dy <= ry; dy += coarse)
      for (let dx = -rx; dx <= rx; dx += coarse) {
        const s = score(t, dy * span + dx) - moving(dx, dy);
        if (s > best.s) best = { s, k, dx, dy };
      }
  });
  const around = best;
  for (let k = Math.max(0, around.k - 1); k <= Math.min(turns.length - 1, around.k + 1); k++)
    for (let dy = around.dy - Math.min(coarse, ry); dy <= around.dy + Math.min(coarse, ry); dy++)
      for (let dx = around.dx - Math.min(coarse, rx); dx <= around.dx + Math.min(coarse, rx); dx++) {
        const s = score(turns[k]!, dy * span + dx) - moving(dx, dy);
        if (s > best.s) best = { s, k, dx, dy };
      }
  const found = turns[best.k]!;
  if (mean(found.on, best.dy * span + best.dx) < START_MIN_LIKENESS) return null;
  const [s, co] = [Math.sin(found.angle), Math.cos(found.angle)];
  const head = points.map((p): Vec2 => [o[0] + best.dx + co * (p[0] - o[0]) - s * (p[1] - o[1]), o[1] + best.dy + s * (p[0] - o[0]) + co * (p[1] - o[1])]);
  const start: Vec2 = [o[0] + best.dx, o[1] + best.dy];
  if (side) start[side.vertical ? 0 : 1] = side.at;
  return { start, dir: found.dir, head };
}

/** The bench's colour around the head where it was (the per-channel median of the pixels
 *  `START_SIDE_D` either side of it): what the cable is told from. */
function localBackground(points: Vec2[], d: number, pixel: (x: number, y: number) => [number, number, number] | null): [number, number, number] {
  const samples: [number, number, number][] = [];
  for (let i = 0; i + 1 < points.length; i++) {
    const [a, b] = [points[i]!, points[i + 1]!];
    const l = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
    const n: Vec2 = [-(b[1] - a[1]) / l, (b[0] - a[0]) / l];
    for (const side of [-1, 1]) {
      const p = pixel(a[0] + side * START_SIDE_D * d * n[0], a[1] + side * START_SIDE_D * d * n[1]);
      if (p) samples.push(p);
    }
  }
  const median = (k: number) => samples.map((p) => p[k]!).sort((x, y) => x - y)[Math.floor(samples.length / 2)] ?? 0;
  return [median(0), median(1), median(2)];
}

/** The side of the photo a border start lies on: x = `at` (`vertical`) or y = `at`. */
interface Side {
  vertical: boolean;
  at: number;
}

/** The side of the photo nearest `p`. */
function borderSide(frame: Photo, p: Vec2): Side {
  const [w, h] = [frame.width - 1, frame.height - 1];
  const gaps = [p[0], w - p[0], p[1], h - p[1]];
  const k = gaps.indexOf(Math.min(...gaps));
  return { vertical: k < 2, at: [0, w, 0, h][k]! };
}
