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
//    connector leaves a rest that also fits places slid along it.
// 3. The frame is estimated with the corners moved by that shift. A match weaker than
//    `CONNECTOR_MIN_MATCH` is no connector: the last shift stays, and the frame says so.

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
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const l = Math.hypot(b[0] - a[0], b[1] - a[1]);
  const [n, t] = [exitDirection(spec), [(b[0] - a[0]) / l, (b[1] - a[1]) / l]];
  const corners = [-CONNECTOR_BEHIND, CONNECTOR_FRONT].flatMap((u) =>
    [-CONNECTOR_SIDE, 1 + CONNECTOR_SIDE].map((v) => [a[0] + l * (u * n[0] + v * t[0]!), a[1] + l * (u * n[1] + v * t[1]!)]),
  );
  const xs = corners.map((p) => p[0]!);
  const ys = corners.map((p) => p[1]!);
  const box = clipped(frame, Math.min(...xs), Math.min(...ys), Math.max(...xs) + 1, Math.max(...ys) + 1);
  if (box[2] < 8 || box[3] < 8) return null;
  const grey = greyMat(cv as CvForTracking, frame, box);
  try {
    return { template: new Uint8Array(grey.data), box, shift: [0, 0], score: 1, found: true };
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

/** The best match of `templ` in `image`: its top-left corner in whole pixels, the sub-pixel
 *  offset from there, and its score. `cost` (by top-left corner) is what a place's score
 *  loses in the choice; the score returned is the place's own. */
function bestMatch(cv: CvForTracking, image: Mat, templ: Mat, cost: (x: number, y: number) => number): { x: number; y: number; sub: Vec2; score: number } {
  const result = new cv.Mat();
  try {
    cv.matchTemplate(image, templ, result, cv.TM_CCOEFF_NORMED);
    const r = result.data32F;
    const [rw, rh] = [result.cols, result.rows];
    const at = (x: number, y: number) => r[y * rw + x]!;
    let [bx, by, best] = [0, 0, -Infinity];
    for (let y = 0; y < rh; y++)
      for (let x = 0; x < rw; x++) {
        const v = at(x, y) - cost(x, y);
        if (v > best) [bx, by, best] = [x, y, v];
      }
    const score = at(bx, by);
    // A flat patch (no texture) has no correlation: NaN, never the connector.
    if (!Number.isFinite(score)) return { x: bx, y: by, sub: [0, 0], score: 0 };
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
    result.delete();
  }
}

/** Step 2: where the connector is in `frame`: coarse to fine, the search and the template
 *  first averaged down so that the template's shorter side is `COARSE_SIDE`, then the best
 *  coarse place refined at full size within one coarse step, to a fraction of a pixel. */
export function followConnector(cv: OpenCv, frame: Photo, track: ConnectorTrack, spec: HarnessSpec): ConnectorTrack {
  const ocv = cv as CvForTracking;
  const [bx, by, bw, bh] = track.box;
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const reach = Math.max(2, Math.round(CONNECTOR_REACH * Math.hypot(b[0] - a[0], b[1] - a[1])));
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
    const d = spec.cable_diameter_mm / mmPerPx(spec);
    const moving = (x: number, y: number) => (CONNECTOR_MOTION_COST * Math.hypot(x - lx, y - ly)) / d;
    let [x0, y0] = [0, 0];
    if (f > 1) {
      const coarse = bestMatch(ocv, keep(shrunk(ocv, image, f)), keep(shrunk(ocv, templ, f)), (x, y) => moving(x * f, y * f));
      [x0, y0] = [coarse.x * f, coarse.y * f];
    }
    // The fine window: one coarse step around the coarse place, within the search.
    const [fx, fy] = [Math.max(0, x0 - f), Math.max(0, y0 - f)];
    const [fw, fh] = [Math.min(search[2] - fx, bw + 3 * f), Math.min(search[3] - fy, bh + 3 * f)];
    const fine = bestMatch(ocv, keep(image.roi(new ocv.Rect(fx, fy, fw, fh))), templ, (x, y) => moving(fx + x, fy + y));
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
