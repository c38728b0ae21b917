// `occluder_check` (live mode; ours, beyond the paper, which estimates one photo): a cable
// whose curve runs under something that was not on the bench in the annotated frame (a hand,
// a glove, a tool) is never `ok` in that frame. Skin and a glove's rims pass for a cable's
// colour, so the critique cannot tell a curve guessed under a hand from one seen.
//
// 1. The bench of the first frame followed (the annotated harness, no hand over it): its
//    colours on a grid of cells about D/3 wide, except where a cable or the connector lay
//    (its curves, and the connector, with a margin). A hand already in it would make its
//    place look changed once it leaves.
// 2. In a later frame, a cell of that bench is changed when a channel differs by more than
//    `OCCLUDER_CHANGED` and no curve of this frame runs there (a cable moved onto it).
// 3. The occluders are the changed cells, closed over the channels the curves carve through
//    them, that an opening of `OCCLUDER_MIN_WIDTH_D` keeps, and only where they hold a patch
//    of bare bench changed as wide: a cable the curves missed, or a cable's shadow where it
//    lay and where it lies, changes strips one cable wide; a hand a blob many wide. They are
//    grown by `OCCLUDER_MARGIN_D`. A hand that covers only cables and the narrow gaps between
//    them, no bare bench, is not seen.
// 4. A cable whose curve runs `OCCLUDER_MIN_RUN_D` or more within them is occluded.

import type { HarnessSpec, Vec2 } from '../contract/types.ts';
import type { OpenCv } from './cvops.ts';
import type { Photo } from './driver.ts';

/** A change in a channel (0–255) that is not the camera's noise or a codec's error: as in
 *  `start_visibility` (`START_LOOK_CHANGED`). */
export const OCCLUDER_CHANGED = 40;
/** The narrowest occluder, diameters: wider than a cable and its shadow, or a blurred one. */
export const OCCLUDER_MIN_WIDTH_D = 3;
/** How far past an occluder's edge a curve counts as under it, diameters (the curves through
 *  it carve channels D wide; a cable beside it is half hidden). */
export const OCCLUDER_MARGIN_D = 1;
/** The least length of a curve under an occluder that makes it occluded, diameters. */
export const OCCLUDER_MIN_RUN_D = 1;
/** How far from a changed cell an unjudged one counts as changed, diameters. */
export const OCCLUDER_FILL_D = 1;
/** Around the connector's corner line, diameters: its body behind and the cables' fan-out. */
export const OCCLUDER_CONNECTOR_D = 3;
/** Cells per diameter. */
const CELLS_PER_D = 3;

/** Step 1's bench: one RGB sample per cell, and whether the cell was bench. */
export interface BenchLook {
  /** The cable diameter, px, and the pixels per cell (`CELLS_PER_D` cells per D). */
  dPx: number;
  cell: number;
  /** The grid, cells. */
  width: number;
  height: number;
  /** The annotated frame's colour at each cell's centre, row by row. */
  rgb: Uint8Array;
  /** 1 where that cell showed the bench. */
  bench: Uint8Array;
}

/** A segment and the distance around it (px) left out of the comparison: the connector. */
export interface KeepOut {
  from: Vec2;
  to: Vec2;
  radius: number;
}

/** The connector's corner line where it was annotated and where this frame has it, with
 *  `OCCLUDER_CONNECTOR_D` around: its body and the cables' fan-out, which move with it. */
export function connectorKeepOut(specs: HarnessSpec[], dPx: number): KeepOut[] {
  return specs.map((s) => ({ from: s.connector.first_corner, to: s.connector.second_corner, radius: OCCLUDER_CONNECTOR_D * dPx }));
}

/** Step 1: the bench of `frame`, whose cables' curves are `curves`. */
export function benchLook(frame: Photo, curves: Vec2[][], dPx: number, keepOut: KeepOut[]): BenchLook {
  const cell = Math.max(1, dPx / CELLS_PER_D);
  const [width, height] = [Math.max(1, Math.floor(frame.width / cell)), Math.max(1, Math.floor(frame.height / cell))];
  const rgb = sampleCells(frame, cell, width, height);
  const near = nearMask(width, height, cell, curves, dPx / 2 + 1, keepOut);
  const bench = not(near);
  return { dPx, cell, width, height, rgb, bench };
}

/** Steps 2 and 3: for each cell, 1 under an occluder (grown by the margin); null when
 *  `frame` is not the size of the annotated one, or nothing covers the bench. */
export function occluderMask(cv: OpenCv, frame: Photo, look: BenchLook, curves: Vec2[][], keepOut: KeepOut[]): Uint8Array | null {
  const { dPx, cell, width, height } = look;
  if (Math.floor(frame.width / cell) !== width || Math.floor(frame.height / cell) !== height) return null;
  const now = sampleCells(frame, cell, width, height);
  const near = nearMask(width, height, cell, curves, dPx / 2 + 1, keepOut);
  const dCells = dPx / cell;
  const distanceTo = (source: Uint8Array) => distanceMap(cv, source, width, height);
  // Step 2.
  const changed = new Uint8Array(width * height);
  for (let i = 0; i < width * height; i++) {
    if (!look.bench[i] || near[i]) continue;
    const j = 3 * i;
    if (Math.abs(now[j]! - look.rgb[j]!) > OCCLUDER_CHANGED || Math.abs(now[j + 1]! - look.rgb[j + 1]!) > OCCLUDER_CHANGED || Math.abs(now[j + 2]! - look.rgb[j + 2]!) > OCCLUDER_CHANGED) changed[i] = 1;
  }
  // Step 3. Only where a patch of bare bench changed as wide as the narrowest occluder: a
  // cable that moved leaves strips (its shadow's old and new places) that the closing below
  // can join across its channels, never such a patch. (Such a patch lies within the opening
  // below, which only grows what it is given.) None on most frames without a hand.
  const half = (OCCLUDER_MIN_WIDTH_D * dCells) / 2;
  const plain = distanceTo(not(changed));
  const seeds: number[] = [];
  for (let i = 0; i < plain.length; i++) if (plain[i]! > half) seeds.push(i);
  if (seeds.length === 0) return null;
  // Cells not judged (a cable lay there then, or lies there now) between changed ones
  // count as changed: a hand over a row of cables leaves only the thin gaps between them to
  // compare. A closing: grown by `OCCLUDER_FILL_D`, shrunk back by as much, never onto an
  // unchanged cell of bench; a single strip stays a strip.
  const fill = OCCLUDER_FILL_D * dCells;
  const toChanged = distanceTo(changed);
  const toOutside = distanceTo(above(toChanged, fill));
  const filled = new Uint8Array(changed.length);
  for (let i = 0; i < filled.length; i++) if (changed[i] === 1 || ((!look.bench[i] || near[i] === 1) && toOutside[i]! > fill)) filled[i] = 1;
  // The opening: the cells deeper than half the narrowest width, grown back by as much and
  // the margin, of the parts joined to a patch of bare bench.
  const deep = above(distanceTo(not(filled)), half);
  const joined = connectedTo(cv, filled, width, height, seeds);
  const kept = both(deep, joined);
  const reach = half + OCCLUDER_MARGIN_D * dCells;
  return atMost(distanceTo(kept), reach);
}

/** Step 4: the ids of the cables whose curve runs under an occluder in `frame`. */
export function occludedCables(cv: OpenCv, frame: Photo, look: BenchLook, cables: { id: string; polyline: Vec2[] }[], keepOut: KeepOut[]): string[] {
  return cablesUnder(look, occluderMask(cv, frame, look, cables.map((c) => c.polyline), keepOut), cables);
}

/** Step 4 on a mask from `occluderMask` (null: none). */
function cablesUnder(look: BenchLook, mask: Uint8Array | null, cables: { id: string; polyline: Vec2[] }[]): string[] {
  if (!mask) return [];
  const { dPx, cell, width, height } = look;
  const under = (p: Vec2) => {
    const [x, y] = [Math.floor(p[0] / cell), Math.floor(p[1] / cell)];
    return x >= 0 && y >= 0 && x < width && y < height && mask[y * width + x] === 1;
  };
  return cables
    .filter(({ polyline }) => {
      let run = 0;
      for (let k = 1; k < polyline.length; k++) {
        const [a, b] = [polyline[k - 1]!, polyline[k]!];
        if (under([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2])) run += Math.hypot(b[0] - a[0], b[1] - a[1]);
      }
      return run >= OCCLUDER_MIN_RUN_D * dPx;
    })
    .map((c) => c.id);
}

/** The frame's colour at each cell's centre. */
function sampleCells(frame: Photo, cell: number, width: number, height: number): Uint8Array {
  const out = new Uint8Array(3 * width * height);
  for (let y = 0; y < height; y++) {
    const py = Math.min(frame.height - 1, Math.floor((y + 0.5) * cell));
    for (let x = 0; x < width; x++) {
      const px = Math.min(frame.width - 1, Math.floor((x + 0.5) * cell));
      const [i, j] = [3 * (py * frame.width + px), 3 * (y * width + x)];
      out[j] = frame.rgb[i]!;
      out[j + 1] = frame.rgb[i + 1]!;
      out[j + 2] = frame.rgb[i + 2]!;
    }
  }
  return out;
}

/** 1 where a cell's centre lies within `radius` px of a curve, or of a keep-out segment
 *  within its own radius. */
function nearMask(width: number, height: number, cell: number, curves: Vec2[][], radius: number, keepOut: KeepOut[]): Uint8Array {
  const out = new Uint8Array(width * height);
  const mark = (a: Vec2, b: Vec2, r: number) => {
    const [x0, x1] = [Math.max(0, Math.floor((Math.min(a[0], b[0]) - r) / cell)), Math.min(width - 1, Math.ceil((Math.max(a[0], b[0]) + r) / cell))];
    const [y0, y1] = [Math.max(0, Math.floor((Math.min(a[1], b[1]) - r) / cell)), Math.min(height - 1, Math.ceil((Math.max(a[1], b[1]) + r) / cell))];
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const l2 = dx * dx + dy * dy;
    for (let y = y0; y <= y1; y++)
      for (let x = x0; x <= x1; x++) {
        const [cx, cy] = [(x + 0.5) * cell - a[0], (y + 0.5) * cell - a[1]];
        const t = l2 > 0 ? Math.min(1, Math.max(0, (cx * dx + cy * dy) / l2)) : 0;
        if ((cx - t * dx) ** 2 + (cy - t * dy) ** 2 <= r * r) out[y * width + x] = 1;
      }
  };
  for (const c of curves) for (let k = 1; k < c.length; k++) mark(c[k - 1]!, c[k]!, radius);
  for (const k of keepOut) mark(k.from, k.to, k.radius);
  return out;
}

// Cell-wise operations as plain loops, one per operation: a shared loop calling a different
// callback each time (or typed arrays' `map` and `from`) cost a frame's budget here.

/** 1 where `a` is 0. */
function not(a: Uint8Array): Uint8Array {
  const out = new Uint8Array(a.length);
  for (let i = 0; i < a.length; i++) if (a[i] === 0) out[i] = 1;
  return out;
}

/** 1 where both are 1. */
function both(a: Uint8Array, b: Uint8Array): Uint8Array {
  const out = new Uint8Array(a.length);
  for (let i = 0; i < a.length; i++) if (a[i] === 1 && b[i] === 1) out[i] = 1;
  return out;
}

/** 1 where `d` exceeds `t`. */
function above(d: Float32Array, t: number): Uint8Array {
  const out = new Uint8Array(d.length);
  for (let i = 0; i < d.length; i++) if (d[i]! > t) out[i] = 1;
  return out;
}

/** 1 where `d` is at most `t`. */
function atMost(d: Float32Array, t: number): Uint8Array {
  const out = new Uint8Array(d.length);
  for (let i = 0; i < d.length; i++) if (d[i]! <= t) out[i] = 1;
  return out;
}

/** The cells of `mask` in a component (8-neighbours, opencv.js's `connectedComponents`)
 *  that holds a seed (`seeds`: cell indices). */
function connectedTo(cv: OpenCv, mask: Uint8Array, width: number, height: number, seeds: number[]): Uint8Array {
  const src = new cv.Mat(height, width, cv.CV_8UC1);
  src.data.set(mask);
  const labels = new cv.Mat();
  try {
    cv.connectedComponents(src, labels, 8, cv.CV_32S);
    const label = labels.data32S;
    const seeded = new Uint8Array(width * height + 1);
    for (const i of seeds) if (mask[i]) seeded[label[i]!] = 1;
    const out = new Uint8Array(mask.length);
    for (let i = 0; i < mask.length; i++) if (mask[i] === 1 && seeded[label[i]!] === 1) out[i] = 1;
    return out;
  } finally {
    src.delete();
    labels.delete();
  }
}

/** Each cell's distance (cells) to the nearest cell where `source` is 1 (opencv.js's
 *  `distanceTransform`, as for the edge distance map in `cvops.ts`); far everywhere when
 *  there is none. The 3×3 mask (0.96 across, 1.37 diagonally), not the near-Euclidean 5×5:
 *  with it, 34 of the 101 cable-frames hidden under development 127's arm stayed `ok`,
 *  against 21 (`tests/live.test.ts`). */
function distanceMap(cv: OpenCv, source: Uint8Array, width: number, height: number): Float32Array {
  const src = new cv.Mat(height, width, cv.CV_8UC1);
  const pixels = src.data; // opencv.js makes a new view at each `data`
  for (let i = 0; i < source.length; i++) pixels[i] = source[i] ? 0 : 255;
  const dist = new cv.Mat();
  try {
    cv.distanceTransform(src, dist, cv.DIST_L2, 3);
    return new Float32Array(dist.data32F);
  } finally {
    src.delete();
    dist.delete();
  }
}
