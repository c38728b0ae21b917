// Equivalent descriptions of one photo (issue 15): the transforms of a photo and its spec
// that describe the same harness, each with the map back to the original's coordinates,
// and the comparison of two results. Used by tests/invariance.test.ts and
// tests/bench/invariance.ts.

import type { HarnessSpec, ResultFile, TruthFile, Vec2 } from '../../web/src/contract/types.ts';
import { BEST_PIPELINE, decodePhoto, PAPER_PIPELINE, type Algorithm, type EngineDeps, type Photo, type PipelineOptions } from '../../web/src/engine/driver.ts';
import { mmPerPx, startPoints } from '../../web/src/engine/preprocess.ts';

export interface Case {
  name: string;
  photo: Photo;
  spec: HarnessSpec;
  truth: TruthFile;
}

export type PointMap = (p: Vec2) => Vec2;

/** A transformed case and the map that takes its coordinates back to the original's. */
export interface Transformed {
  photo: Photo;
  spec: HarnessSpec;
  truth: TruthFile;
  back: PointMap;
}

export const CONFIGS: { name: string; algorithm: Algorithm; pipeline: PipelineOptions }[] = [
  { name: 'default FWP-C', algorithm: 'fwp', pipeline: BEST_PIPELINE },
  { name: 'default BWP-C', algorithm: 'bwp', pipeline: BEST_PIPELINE },
  { name: 'paper FWP-C', algorithm: 'fwp', pipeline: PAPER_PIPELINE },
  { name: 'paper BWP-C', algorithm: 'bwp', pipeline: PAPER_PIPELINE },
];

// ---- transforms ----------------------------------------------------------------------

/** The spec and truth with every point moved by `to` (and, for a reflection, the exit side flipped). */
function moveSpec(spec: HarnessSpec, truth: TruthFile, to: PointMap, reflects: boolean): { spec: HarnessSpec; truth: TruthFile } {
  const s = structuredClone(spec);
  s.connector.first_corner = to(s.connector.first_corner);
  s.connector.second_corner = to(s.connector.second_corner);
  if (reflects) s.exit_side = s.exit_side === 'left' ? 'right' : 'left';
  for (const c of s.cables) if (c.start_px) c.start_px = to(c.start_px);
  const t = structuredClone(truth);
  for (const c of t.cables) c.polyline = c.polyline.map(to);
  return { spec: s, truth: t };
}

/** The photo remapped pixel for pixel: `from(x', y')` is the source pixel of each new one. */
function remap(photo: Photo, width: number, height: number, from: (x: number, y: number) => [number, number]): Photo {
  const rgb = new Uint8Array(width * height * 3);
  for (let y = 0; y < height; y++)
    for (let x = 0; x < width; x++) {
      const [sx, sy] = from(x, y);
      const i = (sy * photo.width + sx) * 3;
      rgb.set(photo.rgb.subarray(i, i + 3), (y * width + x) * 3);
    }
  return { width, height, rgb, orientation: 1 };
}

export const EXACT: Record<string, (c: Case) => Transformed> = {
  'corners swapped, cables reversed, exit side flipped': (c) => {
    const spec = structuredClone(c.spec);
    [spec.connector.first_corner, spec.connector.second_corner] = [spec.connector.second_corner, spec.connector.first_corner];
    spec.cables.reverse();
    spec.exit_side = spec.exit_side === 'left' ? 'right' : 'left';
    return { photo: c.photo, spec, truth: c.truth, back: (p) => p };
  },
  'rotated 90°': (c) => {
    const { width: W, height: H } = c.photo;
    const to: PointMap = ([x, y]) => [H - 1 - y, x];
    return { photo: remap(c.photo, H, W, (x, y) => [y, H - 1 - x]), ...moveSpec(c.spec, c.truth, to, false), back: ([x, y]) => [y, H - 1 - x] };
  },
  'rotated 180°': (c) => {
    const { width: W, height: H } = c.photo;
    const to: PointMap = ([x, y]) => [W - 1 - x, H - 1 - y];
    return { photo: remap(c.photo, W, H, (x, y) => [W - 1 - x, H - 1 - y]), ...moveSpec(c.spec, c.truth, to, false), back: to };
  },
  'rotated 270°': (c) => {
    const { width: W, height: H } = c.photo;
    const to: PointMap = ([x, y]) => [y, W - 1 - x];
    return { photo: remap(c.photo, H, W, (x, y) => [W - 1 - y, x]), ...moveSpec(c.spec, c.truth, to, false), back: ([x, y]) => [W - 1 - y, x] };
  },
  mirrored: (c) => {
    const { width: W, height: H } = c.photo;
    const to: PointMap = ([x, y]) => [W - 1 - x, y];
    return { photo: remap(c.photo, W, H, (x, y) => [W - 1 - x, y]), ...moveSpec(c.spec, c.truth, to, true), back: to };
  },
  'starts as start_px': (c) => {
    const spec = structuredClone(c.spec);
    const starts = startPoints(c.spec);
    for (const k of spec.cables) {
      k.start_px = starts.get(k.id)!;
      delete k.offset_mm;
    }
    return { photo: c.photo, spec, truth: c.truth, back: (p) => p };
  },
  'starts as offset_mm': (c) => {
    const spec = structuredClone(c.spec);
    const starts = startPoints(c.spec);
    const a = c.spec.connector.first_corner;
    for (const k of spec.cables) {
      const p = starts.get(k.id)!;
      k.offset_mm = Math.hypot(p[0] - a[0], p[1] - a[1]) * mmPerPx(c.spec);
      delete k.start_px;
    }
    return { photo: c.photo, spec, truth: c.truth, back: (p) => p };
  },
};

export function resized(deps: EngineDeps, c: Case, factor: number): Transformed {
  const cv = deps.cv as unknown as {
    Mat: new (rows?: number, cols?: number, type?: number) => { data: Uint8Array; delete(): void };
    Size: new (w: number, h: number) => unknown;
    resize(src: unknown, dst: unknown, size: unknown, fx: number, fy: number, interpolation: number): void;
    CV_8UC3: number;
    INTER_AREA: number;
    INTER_LINEAR: number;
  };
  const { width: W, height: H } = c.photo;
  const [w, h] = [Math.round(W * factor), Math.round(H * factor)];
  const src = new cv.Mat(H, W, cv.CV_8UC3);
  const dst = new cv.Mat();
  try {
    src.data.set(c.photo.rgb);
    cv.resize(src, dst, new cv.Size(w, h), 0, 0, factor < 1 ? cv.INTER_AREA : cv.INTER_LINEAR);
    const [sx, sy] = [w / W, h / H];
    const to: PointMap = ([x, y]) => [(x + 0.5) * sx - 0.5, (y + 0.5) * sy - 0.5];
    const moved = moveSpec(c.spec, c.truth, to, false);
    return { photo: { width: w, height: h, rgb: new Uint8Array(dst.data), orientation: 1 }, ...moved, back: ([x, y]) => [(x + 0.5) / sx - 0.5, (y + 0.5) / sy - 0.5] };
  } finally {
    src.delete();
    dst.delete();
  }
}

export function reencoded(deps: EngineDeps, c: Case, quality: number): Transformed {
  const core = deps.core as unknown as { encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array };
  const photo = decodePhoto(deps.core, core.encode_jpeg(c.photo.width, c.photo.height, c.photo.rgb, quality));
  return { photo, spec: c.spec, truth: c.truth, back: (p) => p };
}

// ---- comparison ----------------------------------------------------------------------

function distanceToPolyline(p: Vec2, line: Vec2[]): number {
  let best = Infinity;
  for (let i = 1; i < line.length; i++) {
    const [a, b] = [line[i - 1]!, line[i]!];
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy || 1)));
    best = Math.min(best, Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy));
  }
  return line.length === 1 ? Math.hypot(p[0] - line[0]![0], p[1] - line[0]![1]) : best;
}

/** The cables whose status differs or whose curves part by more than `tolerance` px. */
export function differences(a: ResultFile, b: ResultFile, back: PointMap, tolerance: number): string[] {
  const out: string[] = [];
  for (const ca of a.cables) {
    const cb = b.cables.find((k) => k.id === ca.id);
    if (!cb) {
      out.push(`${ca.id} missing`);
      continue;
    }
    const pb = cb.polyline.map(back);
    const far = Math.max(0, ...ca.polyline.map((p) => distanceToPolyline(p, pb)), ...pb.map((p) => distanceToPolyline(p, ca.polyline)));
    if (cb.status !== ca.status || far > tolerance) out.push(`${ca.id} ${ca.status}→${cb.status}, ${(far / (4 * tolerance)).toFixed(2)} D apart`);
  }
  return out;
}

export const RESAMPLING: Record<string, (deps: EngineDeps, c: Case) => Transformed> = {
  'scaled by 0.5': (deps, c) => resized(deps, c, 0.5),
  'scaled by 1.5': (deps, c) => resized(deps, c, 1.5),
  're-encoded as JPEG at quality 70': (deps, c) => reencoded(deps, c, 70),
};

export const diameterPx = (spec: HarnessSpec) => spec.cable_diameter_mm / mmPerPx(spec);
