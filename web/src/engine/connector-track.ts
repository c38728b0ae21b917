// Following the connector in live mode (issue 17; ours, beyond the paper, which estimates
// one photo with the connector where the operator clicked it): `connector_tracking`.
// A harness handled on the bench slides, and with it the connector; the annotation's corners
// are then wrong for every cable. Steps:
// 1. On the first frame, the patch around the annotated corners (the connector's body behind
//    them, little of the cables in front) becomes the template, in grey.
// 2. On each later frame, the template is matched (normalised cross-correlation,
//    opencv.js `matchTemplate`) over a window around where it was last found, coarse to
//    fine; the best match, to a fraction of a pixel, is the connector's shift from the
//    annotated frame. The cables hardly enter the template, so their sway does not move it
//    (a static connector under swaying cables: within 0.03 px). Of places that match alike
//    the nearest to the last one wins (`CONNECTOR_MOTION_COST`): a hand over part of the
//    connector leaves a rest that also fits places slid along it. The template is matched
//    as cells along the connector, a covered cell counting as nothing (`connector_cells`),
//    so that the covered part does not drag the true place below one slid along the row.
// 3. The frame is estimated with the corners moved by that shift. A match weaker than
//    `CONNECTOR_MIN_MATCH` is no connector: the last shift stays, and the frame says so.
// 4. `start_visibility`: where each cable leaves the connector, the frame is compared with
//    the annotated one (moved by the shift). A start the frame shows otherwise (a hand or a
//    tool over it) cannot be told from its neighbours' (the curve is guessed under the cover
//    and may well be the next cable of its colour), so that cable is not `ok` in that frame.

import type { AnySpec, HarnessSpec, Vec2 } from '../contract/types.ts';
import type { Mat, OpenCv } from './cvops.ts';
import type { Photo } from './driver.ts';
import { exitDirection, mmPerPx } from './preprocess.ts';

/** The template, in shares of the connector's length: `CONNECTOR_BEHIND` behind the corner
 *  line (the connector's body), `CONNECTOR_FRONT` in front of it (the cables' first
 *  millimetres, which bend with the cables and so pull the match), `CONNECTOR_SIDE` beyond
 *  each corner along it; the box around that rectangle. */
export const CONNECTOR_BEHIND = 0.3;
export const CONNECTOR_FRONT = 0.05;
export const CONNECTOR_SIDE = 0.15;
/** The farthest the connector is looked for from where it was last, as a share of its
 *  length: a harness slid by hand moves about that between two frames at 10–20 frames/s. */
export const CONNECTOR_REACH = 0.5;
/** The weakest match that is the connector (normalised cross-correlation; 1 = the same). */
export const CONNECTOR_MIN_MATCH = 0.6;
/** What a place's match loses per cable diameter it lies from the last frame's place: of
 *  places that fit alike the nearest wins, as for free cables' starts (`start_tracking.rs`'s
 *  `START_MOTION_COST`, the same value). */
export const CONNECTOR_MOTION_COST = 0.05;

/** Step 4's patch around a cable's start, in diameters: `START_LOOK_BEHIND_D` into the
 *  connector's body, `START_LOOK_FRONT_D` along the cable's first stretch (it hardly sways
 *  there), `START_LOOK_HALF_WIDTH_D` either side along the connector (the cable and a little
 *  of the gap beside it). Our choices, not tuned. */
export const START_LOOK_BEHIND_D = 1;
export const START_LOOK_FRONT_D = 1.5;
export const START_LOOK_HALF_WIDTH_D = 0.75;
/** The patch is looked for within `START_LOOK_SEARCH_D` of the shifted place and turned by
 *  up to `START_LOOK_TURN_DEG` either way (`START_LOOK_TURN_STEP_DEG` apart): the shift does
 *  not follow a connector that turns, and a turn of 15° about the middle of a 24 mm
 *  connector moves the ends of its edge by about 1.5 D. */
export const START_LOOK_SEARCH_D = 1.5;
export const START_LOOK_TURN_DEG = 15;
export const START_LOOK_TURN_STEP_DEG = 5;
/** A pixel has changed when a channel differs by more than this from the annotated frame
 *  (0–255): well above a camera's noise and a codec's error, well below what a hand or a
 *  glove over a connector changes. */
export const START_LOOK_CHANGED = 40;
/** The start is hidden when more than this share of its patch changed at every place and
 *  turn searched. */
export const START_HIDDEN_SHARE = 0.5;

export interface ConnectorTrack {
  /** The first frame's patch around the connector, grey, row by row. */
  template: Uint8Array;
  /** Where that patch lies in the first frame: x, y, width, height (px). */
  box: Box;
  /** The connector's shift from the first frame, px (to a fraction of a pixel). */
  shift: Vec2;
  /** The best match in the last frame (normalised cross-correlation). */
  score: number;
  /** Whether that match was the connector (≥ `CONNECTOR_MIN_MATCH`). */
  found: boolean;
  /** The first frame's colours where the cables leave the connector (step 4); null where
   *  that band lies off the frame. */
  look: StartLook | null;
}

/** The first frame's RGB, row by row, in the box x, y, w, h around the connector's corner
 *  line, as wide as step 4's patches need. */
export interface StartLook {
  rgb: Uint8Array;
  box: Box;
}

type CvForTracking = OpenCv & {
  matchTemplate(image: Mat, templ: Mat, result: Mat, method: number): void;
  minMaxLoc(src: Mat): { maxVal: number; maxLoc: { x: number; y: number } };
  cvtColor(src: Mat, dst: Mat, code: number): void;
  Rect: new (x: number, y: number, w: number, h: number) => unknown;
  TM_CCOEFF_NORMED: number;
  COLOR_RGB2GRAY: number;
};

const isHarness = (spec: AnySpec): spec is HarnessSpec => 'connector' in spec && spec.connector !== undefined;

/** The frame's pixels in the box x, y, w, h as a grey Mat (opencv.js's RGB to grey); the
 *  caller deletes it. */
function greyMat(cv: CvForTracking, frame: Photo, [x, y, w, h]: Box): Mat {
  const rgb = new cv.Mat(h, w, cv.CV_8UC3);
  try {
    for (let r = 0; r < h; r++) rgb.data.set(frame.rgb.subarray(3 * ((y + r) * frame.width + x), 3 * ((y + r) * frame.width + x + w)), 3 * r * w);
    const grey = new cv.Mat();
    cv.cvtColor(rgb, grey, cv.COLOR_RGB2GRAY);
    return grey;
  } finally {
    rgb.delete();
  }
}

type Box = [number, number, number, number];

/** The box x0..x1 × y0..y1 clipped to the frame, as x, y, width, height in whole pixels. */
function clipped(frame: Photo, x0: number, y0: number, x1: number, y1: number): Box {
  const [a, b] = [Math.max(0, Math.floor(x0)), Math.max(0, Math.floor(y0))];
  const [c, d] = [Math.min(frame.width, Math.ceil(x1)), Math.min(frame.height, Math.ceil(y1))];
  return [a, b, Math.max(0, c - a), Math.max(0, d - b)];
}

/** Step 1: the template from the annotated frame; null for a spec without a connector (free
 *  cables) or a connector too close to the border to hold a patch. */
export function startConnectorTrack(cv: OpenCv, frame: Photo, spec: AnySpec): ConnectorTrack | null {
  if (!isHarness(spec)) return null;
  const { a, t, n, length: l } = connectorAxes(spec);
  const corners = [-CONNECTOR_BEHIND, CONNECTOR_FRONT].flatMap((u) =>
    [-CONNECTOR_SIDE, 1 + CONNECTOR_SIDE].map((v) => [a[0] + l * (u * n[0] + v * t[0]!), a[1] + l * (u * n[1] + v * t[1]!)]),
  );
  const xs = corners.map((p) => p[0]!);
  const ys = corners.map((p) => p[1]!);
  const box = clipped(frame, Math.min(...xs), Math.min(...ys), Math.max(...xs) + 1, Math.max(...ys) + 1);
  if (box[2] < 8 || box[3] < 8) return null;
  const grey = greyMat(cv as CvForTracking, frame, box);
  try {
    return { template: new Uint8Array(grey.data), box, shift: [0, 0], score: 1, found: true, look: startLook(frame, spec) };
  } finally {
    grey.delete();
  }
}

/** The template's shorter side at the coarse level of the search, px. */
const COARSE_SIDE = 12;

/** `m` averaged over blocks of f × f (opencv.js's INTER_AREA at a whole factor), the partial
 *  blocks at the edges dropped; the caller deletes it. */
function shrunk(cv: CvForTracking, m: Mat, f: number): Mat {
  const [w, h] = [Math.floor(m.cols / f), Math.floor(m.rows / f)];
  const whole = m.roi(new cv.Rect(0, 0, w * f, h * f));
  try {
    const out = new cv.Mat();
    cv.resize(whole, out, new cv.Size(w, h), 0, 0, cv.INTER_AREA);
    return out;
  } finally {
    whole.delete();
  }
}

/** `connector_cells`: the template is matched as `CONNECTOR_CELLS` cells along the
 *  connector, and a place scores the mean of its cells' correlations, each counted from
 *  `CONNECTOR_CELL_FLOOR` up: a cell a hand or a tool covers matches nothing and counts as
 *  nothing, instead of pulling the whole template's correlation down until a place slid along
 *  the row of cables (where repeated colours repeat the row) scores better than the true one.
 *  Every cell counts, the connector's ends too, which tell a place from one slid by a cable's
 *  pitch. Ours; not tuned. */
export const CONNECTOR_CELLS = 6;
export const CONNECTOR_CELL_FLOOR = 0;

/** The best match of `templ` in `image`: its top-left corner in whole pixels, the sub-pixel
 *  offset from there, and its score (`connector_cells`; the template cut across `alongY`,
 *  the connector's direction in the image, or across x). `cost` (by top-left corner) is what
 *  a place's score loses in the choice; the score returned is the place's own. */
function bestMatch(cv: CvForTracking, image: Mat, templ: Mat, alongY: boolean, cost: (x: number, y: number) => number): { x: number; y: number; sub: Vec2; score: number } {
  const [tw, th] = [templ.cols, templ.rows];
  const [rw, rh] = [image.cols - tw + 1, image.rows - th + 1];
  const length = alongY ? th : tw;
  // Cells at least 2 px long; a template too short for two is matched whole.
  const cells = Math.max(1, Math.min(CONNECTOR_CELLS, Math.floor(length / 2)));
  const maps: { r: Float32Array; w: number }[] = [];
  const mats: Mat[] = [];
  try {
    for (let j = 0; j < cells; j++) {
      const [from, to] = [Math.round((j * length) / cells), Math.round(((j + 1) * length) / cells)];
      const [ox, oy, cw, ch] = alongY ? [0, from, tw, to - from] : [from, 0, to - from, th];
      const cell = templ.roi(new cv.Rect(ox, oy, cw, ch));
      // Only where the cell lies when the whole template takes one of its places.
      const within = image.roi(new cv.Rect(ox, oy, rw + cw - 1, rh + ch - 1));
      const result = new cv.Mat();
      mats.push(cell, within, result);
      cv.matchTemplate(within, cell, result, cv.TM_CCOEFF_NORMED);
      maps.push({ r: result.data32F, w: result.cols });
    }
    const scores = new Float32Array(rw * rh);
    for (let y = 0; y < rh; y++)
      for (let x = 0; x < rw; x++) {
        let sum = 0;
        for (const m of maps) {
          const v = m.r[y * m.w + x]!;
          // A flat cell (no texture) has no correlation (NaN): it counts as nothing.
          sum += Number.isFinite(v) ? Math.max(CONNECTOR_CELL_FLOOR, v) : CONNECTOR_CELL_FLOOR;
        }
        scores[y * rw + x] = sum / cells;
      }
    const at = (x: number, y: number) => scores[y * rw + x]!;
    let [bx, by, best] = [0, 0, -Infinity];
    for (let y = 0; y < rh; y++)
      for (let x = 0; x < rw; x++) {
        const v = at(x, y) - cost(x, y);
        if (v > best) [bx, by, best] = [x, y, v];
      }
    const score = at(bx, by);
    // Sub-pixel: the vertex of the parabola through the best match and its two neighbours,
    // along x and along y.
    const vertex = (lo: number, mid: number, hi: number) => {
      const curve = lo - 2 * mid + hi;
      return curve < 0 ? Math.max(-0.5, Math.min(0.5, (lo - hi) / (2 * curve))) : 0;
    };
    const dx = bx > 0 && bx < rw - 1 ? vertex(at(bx - 1, by), score, at(bx + 1, by)) : 0;
    const dy = by > 0 && by < rh - 1 ? vertex(at(bx, by - 1), score, at(bx, by + 1)) : 0;
    return { x: bx, y: by, sub: [dx, dy], score };
  } finally {
    for (const m of mats) m.delete();
  }
}

/** Step 2: where the connector is in `frame`: coarse to fine, the search and the template
 *  first averaged down so that the template's shorter side is `COARSE_SIDE`, then the best
 *  coarse place refined at full size within one coarse step, to a fraction of a pixel. */
export function followConnector(cv: OpenCv, frame: Photo, track: ConnectorTrack, spec: HarnessSpec): ConnectorTrack {
  const ocv = cv as CvForTracking;
  const [bx, by, bw, bh] = track.box;
  const { d, t, length } = connectorAxes(spec);
  const reach = Math.max(2, Math.round(CONNECTOR_REACH * length));
  const [sx, sy] = track.shift.map(Math.round) as Vec2;
  const search = clipped(frame, bx + sx - reach, by + sy - reach, bx + sx + bw + reach, by + sy + bh + reach);
  // The template no longer fits in the frame there (the connector left the picture).
  if (search[2] < bw || search[3] < bh) return { ...track, score: 0, found: false };
  const mats: Mat[] = [];
  const keep = <T extends Mat>(m: T): T => (mats.push(m), m);
  try {
    const image = keep(greyMat(ocv, frame, search));
    const templ = keep(new ocv.Mat(bh, bw, ocv.CV_8UC1));
    templ.data.set(track.template);
    const f = Math.max(1, Math.floor(Math.min(bw, bh) / COARSE_SIDE));
    // Of places that fit alike the nearest wins (`CONNECTOR_MOTION_COST`): where a hand
    // covers part of the connector, the rest of it fits a place slid along the row of cables.
    const [lx, ly] = [bx + track.shift[0] - search[0], by + track.shift[1] - search[1]];
    const moving = (x: number, y: number) => (CONNECTOR_MOTION_COST * Math.hypot(x - lx, y - ly)) / d;
    const alongY = Math.abs(t[1]) >= Math.abs(t[0]);
    let [x0, y0] = [0, 0];
    if (f > 1) {
      const coarse = bestMatch(ocv, keep(shrunk(ocv, image, f)), keep(shrunk(ocv, templ, f)), alongY, (x, y) => moving(x * f, y * f));
      [x0, y0] = [coarse.x * f, coarse.y * f];
    }
    // The fine window: one coarse step around the coarse place, within the search.
    const [fx, fy] = [Math.max(0, x0 - f), Math.max(0, y0 - f)];
    const [fw, fh] = [Math.min(search[2] - fx, bw + 3 * f), Math.min(search[3] - fy, bh + 3 * f)];
    const fine = bestMatch(ocv, keep(image.roi(new ocv.Rect(fx, fy, fw, fh))), templ, alongY, (x, y) => moving(fx + x, fy + y));
    if (fine.score < CONNECTOR_MIN_MATCH) return { ...track, score: fine.score, found: false };
    return { ...track, shift: [search[0] + fx + fine.x + fine.sub[0] - bx, search[1] + fy + fine.y + fine.sub[1] - by], score: fine.score, found: true };
  } finally {
    for (const m of mats) m.delete();
  }
}

/** Step 3: the spec with its connector's corners moved by `shift`. */
export function shiftedSpec<S extends AnySpec>(spec: S, shift: Vec2): S {
  if (!isHarness(spec) || (shift[0] === 0 && shift[1] === 0)) return spec;
  const move = (p: Vec2): Vec2 => [p[0] + shift[0], p[1] + shift[1]];
  return { ...spec, connector: { ...spec.connector, first_corner: move(spec.connector.first_corner), second_corner: move(spec.connector.second_corner) } };
}

/** The cable diameter and the connector's frame: its first corner, the unit vector along it
 *  (`t`, first to second corner), the exit direction (`n`) and its length, px. */
function connectorAxes(spec: HarnessSpec): { d: number; a: Vec2; t: Vec2; n: Vec2; length: number } {
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const length = Math.hypot(b[0] - a[0], b[1] - a[1]);
  return { d: spec.cable_diameter_mm / mmPerPx(spec), a, t: [(b[0] - a[0]) / length, (b[1] - a[1]) / length], n: exitDirection(spec), length };
}

/** Step 4's reference: the first frame's colours along the corner line, as far behind, in
 *  front and beyond the corners as a start's patch reaches. */
function startLook(frame: Photo, spec: HarnessSpec): StartLook | null {
  const { d, a, t, n, length } = connectorAxes(spec);
  const side = START_LOOK_HALF_WIDTH_D * d;
  const corners = [-START_LOOK_BEHIND_D * d, START_LOOK_FRONT_D * d].flatMap((u) =>
    [-side, length + side].map((v) => [a[0] + u * n[0] + v * t[0], a[1] + u * n[1] + v * t[1]]),
  );
  const xs = corners.map((p) => p[0]!);
  const ys = corners.map((p) => p[1]!);
  const box = clipped(frame, Math.min(...xs), Math.min(...ys), Math.max(...xs) + 1, Math.max(...ys) + 1);
  if (box[2] === 0 || box[3] === 0) return null;
  const [x, y, w, h] = box;
  const rgb = new Uint8Array(3 * w * h);
  for (let r = 0; r < h; r++) rgb.set(frame.rgb.subarray(3 * ((y + r) * frame.width + x), 3 * ((y + r) * frame.width + x + w)), 3 * r * w);
  return { rgb, box };
}

/** Step 4: the ids of the cables whose start `frame` shows otherwise than the annotated
 *  frame did (`spec`: the annotation, its corners not moved). A cable's start is where its
 *  curve's first point (`polyline`, this frame's px), less the connector's shift, meets the
 *  corner line. Hidden: more than `START_HIDDEN_SHARE` of the patch around it changed by
 *  more than `START_LOOK_CHANGED`, at every place and turn searched. A start whose patch lies
 *  mostly outside either frame is not judged. */
export function hiddenStarts(frame: Photo, track: ConnectorTrack, spec: HarnessSpec, cables: { id: string; polyline: Vec2[] }[]): string[] {
  const look = track.look;
  if (!look) return [];
  const { d, a, t, n } = connectorAxes(spec);
  const [lx, ly, lw, lh] = look.box;
  // The patch's points around the start, whole pixels along the connector's own axes.
  const grid: Vec2[] = [];
  // Every other pixel each way: a quarter of the comparisons, about the same share.
  for (let u = -START_LOOK_BEHIND_D * d; u <= START_LOOK_FRONT_D * d; u += 2)
    for (let v = -START_LOOK_HALF_WIDTH_D * d; v <= START_LOOK_HALF_WIDTH_D * d; v += 2) grid.push([u * n[0] + v * t[0], u * n[1] + v * t[1]]);
  // The turns searched, none first; under each, the places, nearest first: a start in view
  // is settled at its own place.
  const turns = [0];
  for (let deg = START_LOOK_TURN_STEP_DEG; deg <= START_LOOK_TURN_DEG; deg += START_LOOK_TURN_STEP_DEG) turns.push(deg, -deg);
  const reach = Math.round(START_LOOK_SEARCH_D * d);
  const moves: Vec2[] = [];
  for (let dy = -reach; dy <= reach; dy++) for (let dx = -reach; dx <= reach; dx++) if (dx * dx + dy * dy <= reach * reach) moves.push([dx, dy]);
  moves.sort((p, q) => p[0] ** 2 + p[1] ** 2 - (q[0] ** 2 + q[1] ** 2));
  const [r, c] = [frame.rgb, look.rgb];
  const hidden: string[] = [];
  for (const { id, polyline } of cables) {
    const p = polyline[0];
    if (!p || !Number.isFinite(p[0]) || !Number.isFinite(p[1])) continue;
    // The start in the annotated frame: along the corner line from the first corner.
    const along = (p[0] - track.shift[0] - a[0]) * t[0] + (p[1] - track.shift[1] - a[1]) * t[1];
    const s0: Vec2 = [a[0] + along * t[0], a[1] + along * t[1]];
    // Each patch pixel's colour in the annotated frame, where it lies inside the look, and its
    // offset from the start.
    const refs: { ref: number; ox: number; oy: number }[] = [];
    for (const [ox, oy] of grid) {
      const [rx, ry] = [Math.round(s0[0] + ox) - lx, Math.round(s0[1] + oy) - ly];
      if (rx >= 0 && ry >= 0 && rx < lw && ry < lh) refs.push({ ref: 3 * (ry * lw + rx), ox, oy });
    }
    if (refs.length < grid.length / 2) continue;
    // In this frame, around the curve's start.
    const [cx, cy] = p;
    /** The share of `at` changed from the look, moved by (dx, dy); null where too little of it
     *  lies in the frame. Counting stops once past `START_HIDDEN_SHARE`: not this place. */
    const changedShare = (at: { ref: number; x: number; y: number }[], dx: number, dy: number): number | null => {
      let [compared, changed] = [0, 0];
      for (const { ref, x, y } of at) {
        const [fx, fy] = [x + dx, y + dy];
        if (fx < 0 || fy < 0 || fx >= frame.width || fy >= frame.height) continue;
        const i = 3 * (fy * frame.width + fx);
        compared++;
        if (Math.abs(r[i]! - c[ref]!) > START_LOOK_CHANGED || Math.abs(r[i + 1]! - c[ref + 1]!) > START_LOOK_CHANGED || Math.abs(r[i + 2]! - c[ref + 2]!) > START_LOOK_CHANGED)
          if (++changed > START_HIDDEN_SHARE * at.length) return 1;
      }
      return compared < grid.length / 2 ? null : changed / compared;
    };
    let [judged, shows] = [false, false];
    search: for (const deg of turns) {
      const [cos, sin] = [Math.cos((deg * Math.PI) / 180), Math.sin((deg * Math.PI) / 180)];
      const turned = refs.map(({ ref, ox, oy }) => ({ ref, x: Math.round(cx + cos * ox - sin * oy), y: Math.round(cy + sin * ox + cos * oy) }));
      for (const [dx, dy] of moves) {
        const share = changedShare(turned, dx, dy);
        if (share === null) continue;
        judged = true;
        if (share <= START_HIDDEN_SHARE) {
          shows = true;
          break search;
        }
      }
    }
    if (judged && !shows) hidden.push(id);
  }
  return hidden;
}
