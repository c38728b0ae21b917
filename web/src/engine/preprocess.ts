// Preprocessing (Section 3.1): scale from the connector, the resize that gives each
// cable px/D pixels, and a working frame rotated so the cables run along +x, cropped
// to the region they can reach. Pure geometry; opencv.js applies it (cvops.ts).

import type { HarnessSpec, Vec2 } from '../contract/types.ts';

export const PX_PER_D_MIN = 2;
export const PX_PER_D_MAX = 8;

/** mm per original pixel, from the connector edge and its real width (Section 3.1). */
export function mmPerPx(spec: HarnessSpec): number {
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  return spec.connector.width_mm / Math.hypot(b[0] - a[0], b[1] - a[1]);
}

/** Unit vector along the connector edge, first → second corner. */
function edgeDirection(spec: HarnessSpec): Vec2 {
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const len = Math.hypot(b[0] - a[0], b[1] - a[1]);
  return [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
}

/** Direction the cables leave in: the right-hand normal of first → second on screen (y down), or its opposite. */
export function exitDirection(spec: HarnessSpec): Vec2 {
  const [ex, ey] = edgeDirection(spec);
  const sign = spec.exit_side === 'left' ? -1 : 1;
  const snap = (v: number) => (Math.abs(v) < 1e-12 ? 0 : v);
  return [snap(-ey * sign), snap(ex * sign)];
}

/** Theoretical start point of every cable, original pixels: start_px, else offset_mm, else i/(n+1) along the edge. */
export function startPoints(spec: HarnessSpec): Map<string, Vec2> {
  const [a] = [spec.connector.first_corner];
  const [ex, ey] = edgeDirection(spec);
  const edgeLen = spec.connector.width_mm / mmPerPx(spec);
  const n = spec.cables.length;
  const out = new Map<string, Vec2>();
  spec.cables.forEach((c, i) => {
    if (c.start_px) out.set(c.id, c.start_px);
    else {
      const along = c.offset_mm !== undefined ? c.offset_mm / mmPerPx(spec) : ((i + 1) / (n + 1)) * edgeLen;
      out.set(c.id, [a[0] + ex * along, a[1] + ey * along]);
    }
  });
  return out;
}

export interface FramePlan {
  /** Resized image size (INTER_AREA). */
  resized: Vec2;
  /** Affine resized → working: [a, b, c, d, e, f] for x' = a·x + b·y + c, y' = d·x + e·y + f. */
  rotation: [number, number, number, number, number, number];
  /** Affine original → working (the composition), same layout. */
  toWorking: [number, number, number, number, number, number];
  /** Working image size. */
  size: Vec2;
  /** Working x of the connector edge: left of it is the connector body. */
  xConnector: number;
  /** True when the rotation is a multiple of 90°, so no pixel is interpolated or invented. */
  axisAligned: boolean;
  pxPerD: number;
  /** Working pixels per mm. */
  pxPerMm: number;
  /** Original pixels per diameter. */
  dPx: number;
}

/** Plans the working frame for an image of `width` × `height` original pixels. */
export function planFrame(spec: HarnessSpec, width: number, height: number, pxPerD: number): FramePlan {
  const mmpp = mmPerPx(spec);
  const dPx = spec.cable_diameter_mm / mmpp;
  const s = pxPerD / dPx; // Section 3.1: size · D / (mm/px · px/D) expressed as a factor
  const resized: Vec2 = [Math.max(1, Math.round(width * s)), Math.max(1, Math.round(height * s))];
  const sx = resized[0] / width;
  const sy = resized[1] / height;
  // Pixel centres: cv.resize maps x_src + 0.5 to (x_dst + 0.5) / scale.
  const toResized = (p: Vec2): Vec2 => [(p[0] + 0.5) * sx - 0.5, (p[1] + 0.5) * sy - 0.5];
  const [nx, ny] = exitDirection(spec);
  const rot = (p: Vec2): Vec2 => [nx * p[0] + ny * p[1], -ny * p[0] + nx * p[1]];

  const cornersR = [spec.connector.first_corner, spec.connector.second_corner].map((c) => rot(toResized(c)));
  const xc = cornersR[0]![0];
  const yLo = Math.min(cornersR[0]![1], cornersR[1]![1]);
  const yHi = Math.max(cornersR[0]![1], cornersR[1]![1]);
  const analysed = spec.cables.filter((c) => !(spec.exclude ?? []).includes(c.id));
  const lengths = analysed.map((c) => c.length_mm ?? Infinity);
  const reach = Math.max(...lengths, 0) * (pxPerD / spec.cable_diameter_mm); // mm → working px
  // Starts may be clicked anywhere; the region must hold them too.
  const starts = [...startPoints(spec).values()].map((p) => rot(toResized(p)));
  const imgCorners = ([[0, 0], [resized[0] - 1, 0], [0, resized[1] - 1], [resized[0] - 1, resized[1] - 1]] as Vec2[]).map(rot);
  const bx0 = Math.min(...imgCorners.map((p) => p[0]));
  const bx1 = Math.max(...imgCorners.map((p) => p[0]));
  const by0 = Math.min(...imgCorners.map((p) => p[1]));
  const by1 = Math.max(...imgCorners.map((p) => p[1]));
  const margin = 2 * pxPerD;
  const xStart = Math.min(xc, ...starts.map((p) => p[0]));
  const x0 = Math.floor(Math.max(bx0, xStart - margin));
  const x1 = Math.ceil(Math.min(bx1, xc + reach + margin));
  const y0 = Math.floor(Math.max(by0, Math.min(yLo, ...starts.map((p) => p[1])) - reach - margin));
  const y1 = Math.ceil(Math.min(by1, Math.max(yHi, ...starts.map((p) => p[1])) + reach + margin));
  const size: Vec2 = [Math.max(2, x1 - x0 + 1), Math.max(2, y1 - y0 + 1)];
  const rotation: FramePlan['rotation'] = [nx, ny, -x0, -ny, nx, -y0];
  // original → resized: x_r = sx·x + (0.5·sx − 0.5); then the rotation.
  const cx = 0.5 * sx - 0.5;
  const cy = 0.5 * sy - 0.5;
  const toWorking: FramePlan['toWorking'] = [
    nx * sx, ny * sy, nx * cx + ny * cy - x0,
    -ny * sx, nx * sy, -ny * cx + nx * cy - y0,
  ];
  const axisAligned = (nx === 0 || ny === 0) && Number.isInteger(nx) && Number.isInteger(ny);
  return { resized, rotation, toWorking, size, xConnector: xc - x0, axisAligned, pxPerD, pxPerMm: pxPerD / spec.cable_diameter_mm, dPx };
}

/** Our rule `quarter_turn_first`: the photo is turned by whole quarter turns (a lossless
 *  permutation of its pixels) until the exit direction lies within ±45° of +x, and only the
 *  rest of the rotation is resampled. A photo taken a quarter turn apart then gives the
 *  same working frame bit for bit; resampling first would give one that differs by
 *  interpolation, which the estimation's thresholds can amplify. Returns the clockwise turns. */
export function quarterTurns(spec: HarnessSpec): 0 | 1 | 2 | 3 {
  const [nx, ny] = exitDirection(spec);
  // Image coordinates (y down): a clockwise quarter turn adds 90° to atan2(y, x).
  const k = Math.round(-Math.atan2(ny, nx) / (Math.PI / 2));
  return (((k % 4) + 4) % 4) as 0 | 1 | 2 | 3;
}

/** Original → turned coordinates after `turns` clockwise quarter turns of a width × height photo, as an affine. */
export function quarterTurnAffine(turns: number, width: number, height: number): FramePlan['toWorking'] {
  let m: FramePlan['toWorking'] = [1, 0, 0, 0, 1, 0];
  let [w, h] = [width, height];
  for (let k = 0; k < turns; k++) {
    // (x, y) → (h − 1 − y, x)
    m = [-m[3], -m[4], h - 1 - m[5], m[0], m[1], m[2]];
    [w, h] = [h, w];
  }
  return m;
}

/** Our rule `mirror_canonical`: after `quarter_turn_first` a photo and its mirror image
 *  differ by a flip of the rows (y → h − 1 − y), and the core's decisions (window lattices,
 *  ties, interpolation) are not all symmetric under it. So one of every mirror pair is
 *  flipped, and both reach the engine as one input, bit for bit. Which one is decided by a
 *  key that the flip negates: the cables' colours read across the connector (the order the
 *  flip reverses) against the same read backwards; for a palindrome of colours, the photo's
 *  brightness below its middle row against above it. True: flip the rows. A photo and spec
 *  symmetric in both are left as they are. Which of a pair is flipped is a convention; this
 *  one leaves the two shared real photos as taken, on which the earlier rounds were
 *  measured and tuned (the other flipped both, and cost FWP-C 2 of their 20 cables). */
export function flipsRows(spec: HarnessSpec, brightnessMoment: () => number): boolean {
  const [nx, ny] = exitDirection(spec);
  const starts = startPoints(spec);
  // Across the connector: the working frame's y before the crop, which the flip negates.
  const across = (p: Vec2) => -ny * p[0] + nx * p[1];
  const colours = [...spec.cables].sort((a, b) => across(starts.get(a.id)!) - across(starts.get(b.id)!)).map((c) => c.color_rgb);
  for (let i = 0, j = colours.length - 1; i < j; i++, j--)
    for (let k = 0; k < 3; k++) if (colours[i]![k] !== colours[j]![k]) return colours[i]![k]! < colours[j]![k]!;
  // `decode::row_brightness_moment`, asked only for a palindrome.
  return brightnessMoment() < 0;
}

/** Original → flipped coordinates of `flipRows`, as an affine. */
export function rowFlipAffine(height: number): FramePlan['toWorking'] {
  return [1, 0, 0, 0, -1, height - 1];
}

/** Interleaved RGB with its rows in reverse order (a lossless permutation). */
export function flipRows(rgb: Uint8Array, width: number, height: number): Uint8Array {
  const out = new Uint8Array(rgb.length);
  const row = width * 3;
  for (let y = 0; y < height; y++) out.set(rgb.subarray(y * row, (y + 1) * row), (height - 1 - y) * row);
  return out;
}

/** The spec's points moved by the affine `m`; a reflection (negative determinant) flips
 *  the exit side, so that the cables still leave the connector on the same side of it. */
export function moveSpecPoints(spec: HarnessSpec, m: FramePlan['toWorking']): HarnessSpec {
  const to = (p: Vec2) => applyAffine(m, p);
  const reflects = m[0] * m[4] - m[1] * m[3] < 0;
  return {
    ...spec,
    ...(reflects ? { exit_side: spec.exit_side === 'left' ? 'right' : 'left' } : {}),
    connector: { ...spec.connector, first_corner: to(spec.connector.first_corner), second_corner: to(spec.connector.second_corner) },
    cables: spec.cables.map((c) => (c.start_px ? { ...c, start_px: to(c.start_px) } : c)),
  };
}

/** The spec's corners and clicked starts rounded to 1/1024 px: two ways of computing one
 *  point (a photo turned or mirrored and back) then agree bit for bit. */
export function quantiseSpecPoints(spec: HarnessSpec): HarnessSpec {
  const q = (p: Vec2): Vec2 => [Math.round(p[0] * 1024) / 1024, Math.round(p[1] * 1024) / 1024];
  return {
    ...spec,
    connector: { ...spec.connector, first_corner: q(spec.connector.first_corner), second_corner: q(spec.connector.second_corner) },
    cables: spec.cables.map((c) => (c.start_px ? { ...c, start_px: q(c.start_px) } : c)),
  };
}

/** a ∘ b: first b, then a. */
export function composeAffine(a: FramePlan['toWorking'], b: FramePlan['toWorking']): FramePlan['toWorking'] {
  return [
    a[0] * b[0] + a[1] * b[3], a[0] * b[1] + a[1] * b[4], a[0] * b[2] + a[1] * b[5] + a[2],
    a[3] * b[0] + a[4] * b[3], a[3] * b[1] + a[4] * b[4], a[3] * b[2] + a[4] * b[5] + a[5],
  ];
}

export function applyAffine(m: FramePlan['toWorking'], p: Vec2): Vec2 {
  return [m[0] * p[0] + m[1] * p[1] + m[2], m[3] * p[0] + m[4] * p[1] + m[5]];
}

export function invertAffine(m: FramePlan['toWorking']): FramePlan['toWorking'] {
  const det = m[0] * m[4] - m[1] * m[3];
  const a = m[4] / det;
  const b = -m[1] / det;
  const d = -m[3] / det;
  const e = m[0] / det;
  return [a, b, -(a * m[2] + b * m[5]), d, e, -(d * m[2] + e * m[5])];
}

/** Inserts points so that consecutive ones are at most `maxStep` apart (the contract's ≤ D). */
export function densify(points: Vec2[], maxStep: number): Vec2[] {
  if (points.length < 2) return points.slice();
  const out: Vec2[] = [points[0]!];
  for (let i = 1; i < points.length; i++) {
    const a = points[i - 1]!;
    const b = points[i]!;
    const k = Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / maxStep);
    for (let j = 1; j <= k; j++) out.push([a[0] + ((b[0] - a[0]) * j) / k, a[1] + ((b[1] - a[1]) * j) / k]);
  }
  return out;
}

/** Distance of `p` from the connector edge towards the exit side, original pixels: how far
 *  along a harness cable's travel the point lies. */
export function distanceFromConnector(spec: HarnessSpec, p: Vec2): number {
  const [nx, ny] = exitDirection(spec);
  const a = spec.connector.first_corner;
  return (p[0] - a[0]) * nx + (p[1] - a[1]) * ny;
}

/** `via` with `p` inserted where the cable passes it (by distance from the connector, the
 *  order `via_px` lists them in); a point within `minGap` px of one already there replaces it. */
export function insertViaPoint(spec: HarnessSpec, via: Vec2[], p: Vec2, minGap = 0): Vec2[] {
  const at = distanceFromConnector(spec, p);
  const kept = via.filter((q) => Math.abs(distanceFromConnector(spec, q) - at) > minGap);
  const i = kept.findIndex((q) => distanceFromConnector(spec, q) > at);
  return i < 0 ? [...kept, p] : [...kept.slice(0, i), p, ...kept.slice(i)];
}
