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
//    (a static connector under swaying cables: within 0.03 px).
// 3. The frame is estimated with the corners moved by that shift. A match weaker than
//    `CONNECTOR_MIN_MATCH` is no connector: the last shift stays, and the frame says so.

import type { AnySpec, HarnessSpec, Vec2 } from '../contract/types.ts';
import type { Mat, OpenCv } from './cvops.ts';
import type { Photo } from './driver.ts';
import { exitDirection } from './preprocess.ts';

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

export interface ConnectorTrack {
  /** The first frame's patch around the connector, grey, row by row. */
  template: Uint8Array;
  /** Where that patch lies in the first frame: x, y, width, height (px). */
  box: [number, number, number, number];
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
  TM_CCOEFF_NORMED: number;
};

const isHarness = (spec: AnySpec): spec is HarnessSpec => 'connector' in spec && spec.connector !== undefined;

/** The grey values (BT.601 weights) of the frame's pixels in the box x, y, w, h. */
function grey(frame: Photo, [x, y, w, h]: [number, number, number, number]): Uint8Array {
  const out = new Uint8Array(w * h);
  for (let r = 0; r < h; r++)
    for (let c = 0; c < w; c++) {
      const i = 3 * ((y + r) * frame.width + x + c);
      out[r * w + c] = (77 * frame.rgb[i]! + 150 * frame.rgb[i + 1]! + 29 * frame.rgb[i + 2]!) >> 8;
    }
  return out;
}

/** The box x0..x1 × y0..y1 clipped to the frame, as x, y, width, height in whole pixels. */
function clipped(frame: Photo, x0: number, y0: number, x1: number, y1: number): [number, number, number, number] {
  const [a, b] = [Math.max(0, Math.floor(x0)), Math.max(0, Math.floor(y0))];
  const [c, d] = [Math.min(frame.width, Math.ceil(x1)), Math.min(frame.height, Math.ceil(y1))];
  return [a, b, Math.max(0, c - a), Math.max(0, d - b)];
}

/** Step 1: the template from the annotated frame; null for a spec without a connector (free
 *  cables) or a connector too close to the border to hold a patch. */
export function startConnectorTrack(frame: Photo, spec: AnySpec): ConnectorTrack | null {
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
  return { template: grey(frame, box), box, shift: [0, 0], score: 1, found: true };
}

/** The template's shorter side at the coarse level of the search, px. */
const COARSE_SIDE = 12;

/** `pixels` (w × h) averaged over blocks of f × f, the partial blocks at the edges dropped. */
function shrunk(pixels: Uint8Array, w: number, h: number, f: number): { data: Uint8Array; w: number; h: number } {
  const [cw, ch] = [Math.floor(w / f), Math.floor(h / f)];
  const data = new Uint8Array(cw * ch);
  for (let r = 0; r < ch; r++)
    for (let c = 0; c < cw; c++) {
      let sum = 0;
      for (let i = 0; i < f; i++) for (let j = 0; j < f; j++) sum += pixels[(r * f + i) * w + c * f + j]!;
      data[r * cw + c] = Math.round(sum / (f * f));
    }
  return { data, w: cw, h: ch };
}

/** The best match of `templ` (tw × th) in `image` (w × h): its top-left corner in whole
 *  pixels, the sub-pixel offset from there, and its score. */
function bestMatch(cv: CvForTracking, image: Uint8Array, w: number, h: number, templ: Uint8Array, tw: number, th: number): { x: number; y: number; sub: Vec2; score: number } {
  const mats: Mat[] = [];
  const keep = <T extends Mat>(m: T): T => (mats.push(m), m);
  try {
    const a = keep(new cv.Mat(h, w, cv.CV_8UC1));
    a.data.set(image);
    const t = keep(new cv.Mat(th, tw, cv.CV_8UC1));
    t.data.set(templ);
    const result = keep(new cv.Mat());
    cv.matchTemplate(a, t, result, cv.TM_CCOEFF_NORMED);
    const { maxVal, maxLoc } = cv.minMaxLoc(result);
    // A flat patch (no texture) has no correlation: NaN, never the connector.
    if (!Number.isFinite(maxVal)) return { x: maxLoc.x, y: maxLoc.y, sub: [0, 0], score: 0 };
    // Sub-pixel: the vertex of the parabola through the best match and its two neighbours,
    // along x and along y.
    const r = result.data32F;
    const [rw, rh] = [w - tw + 1, h - th + 1];
    const at = (x: number, y: number) => r[y * rw + x]!;
    const vertex = (lo: number, mid: number, hi: number) => {
      const curve = lo - 2 * mid + hi;
      return curve < 0 ? Math.max(-0.5, Math.min(0.5, (lo - hi) / (2 * curve))) : 0;
    };
    const dx = maxLoc.x > 0 && maxLoc.x < rw - 1 ? vertex(at(maxLoc.x - 1, maxLoc.y), maxVal, at(maxLoc.x + 1, maxLoc.y)) : 0;
    const dy = maxLoc.y > 0 && maxLoc.y < rh - 1 ? vertex(at(maxLoc.x, maxLoc.y - 1), maxVal, at(maxLoc.x, maxLoc.y + 1)) : 0;
    return { x: maxLoc.x, y: maxLoc.y, sub: [dx, dy], score: maxVal };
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
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const reach = Math.max(2, Math.round(CONNECTOR_REACH * Math.hypot(b[0] - a[0], b[1] - a[1])));
  const [sx, sy] = track.shift.map(Math.round) as Vec2;
  const search = clipped(frame, bx + sx - reach, by + sy - reach, bx + sx + bw + reach, by + sy + bh + reach);
  // The template no longer fits in the frame there (the connector left the picture).
  if (search[2] < bw || search[3] < bh) return { ...track, score: 0, found: false };
  const image = grey(frame, search);
  const f = Math.max(1, Math.floor(Math.min(bw, bh) / COARSE_SIDE));
  let [x0, y0] = [0, 0];
  if (f > 1) {
    const [ci, ct] = [shrunk(image, search[2], search[3], f), shrunk(track.template, bw, bh, f)];
    const coarse = bestMatch(ocv, ci.data, ci.w, ci.h, ct.data, ct.w, ct.h);
    [x0, y0] = [coarse.x * f, coarse.y * f];
  }
  // The fine window: one coarse step around the coarse place, within the search.
  const [fx, fy] = [Math.max(0, x0 - f), Math.max(0, y0 - f)];
  const [fw, fh] = [Math.min(search[2] - fx, bw + 3 * f), Math.min(search[3] - fy, bh + 3 * f)];
  const window = new Uint8Array(fw * fh);
  for (let r = 0; r < fh; r++) window.set(image.subarray((fy + r) * search[2] + fx, (fy + r) * search[2] + fx + fw), r * fw);
  const fine = bestMatch(ocv, window, fw, fh, track.template, bw, bh);
  if (fine.score < CONNECTOR_MIN_MATCH) return { ...track, score: fine.score, found: false };
  return { ...track, shift: [search[0] + fx + fine.x + fine.sub[0] - bx, search[1] + fy + fine.y + fine.sub[1] - by], score: fine.score, found: true };
}

/** Step 3: the spec with its connector's corners moved by `shift`. */
export function shiftedSpec<S extends AnySpec>(spec: S, shift: Vec2): S {
  if (!isHarness(spec) || (shift[0] === 0 && shift[1] === 0)) return spec;
  const move = (p: Vec2): Vec2 => [p[0] + shift[0], p[1] + shift[1]];
  return { ...spec, connector: { ...spec.connector, first_corner: move(spec.connector.first_corner), second_corner: move(spec.connector.second_corner) } };
}
