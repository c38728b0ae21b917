// The per-image classical operations, with opencv.js, done once per image (never per
// cable or per critique iteration): INTER_AREA resize, rotation into the working
// frame, Canny on the colour image, and the distance map to the nearest edge from
// which the core reads any dilation radius as a threshold (Algorithm 1, line 26).

import type { FramePlan } from './preprocess.ts';
import { DEFAULT_CANNY, type CannySettings } from './pipeline-options.generated.ts';

/** The subset of opencv.js this project uses. */
export interface Mat {
  data: Uint8Array;
  data32F: Float32Array;
  data32S: Int32Array;
  rows: number;
  cols: number;
  /** The sub-matrix in a `Rect` (shares the pixels). */
  roi(rect: unknown): Mat;
  delete(): void;
}
export interface OpenCv {
  Mat: { new (): Mat; new (rows: number, cols: number, type: number): Mat; new (rows: number, cols: number, type: number, s: unknown): Mat };
  Size: new (w: number, h: number) => unknown;
  Scalar: new (...v: number[]) => unknown;
  matFromArray(rows: number, cols: number, type: number, data: number[]): Mat;
  resize(src: Mat, dst: Mat, size: unknown, fx: number, fy: number, interpolation: number): void;
  warpAffine(src: Mat, dst: Mat, m: Mat, size: unknown, flags: number, borderMode: number, borderValue: unknown): void;
  Canny(src: Mat, dst: Mat, t1: number, t2: number, aperture: number, l2: boolean): void;
  bitwise_not(src: Mat, dst: Mat): void;
  distanceTransform(src: Mat, dst: Mat, type: number, maskSize: number): void;
  erode(src: Mat, dst: Mat, kernel: Mat): void;
  connectedComponents(src: Mat, labels: Mat, connectivity: number, ltype: number): number;
  getStructuringElement(shape: number, size: unknown): Mat;
  CV_8UC1: number;
  CV_8UC3: number;
  CV_32S: number;
  CV_64F: number;
  INTER_AREA: number;
  INTER_LINEAR: number;
  INTER_NEAREST: number;
  BORDER_CONSTANT: number;
  DIST_L2: number;
  DIST_MASK_PRECISE: number;
  MORPH_RECT: number;
}


export interface PreparedFrame {
  width: number;
  height: number;
  rgb: Uint8Array;
  /** Distance of each pixel to the nearest Canny edge, px. */
  edgeDist: Float32Array;
  /** 1 where the pixel comes from the photo; empty when all do. */
  valid: Uint8Array;
  /** Canny edges (255 = edge), for the app's edge layer. */
  edges: Uint8Array;
  /** Milliseconds per operation (the result's `timings_ms`). */
  timings: { resize: number; rotation: number; canny: number; distance_map: number; photo_mask: number };
}

/** Frames prepared for one photo, by how they were made (`preparedOnce`): a caller that
 *  estimates one photo again (the app's Run, live mode's second pass) keeps one and passes it
 *  as `EstimateOptions.prepared`. The same inputs give the same frame, so results are as
 *  without it. */
export type PreparedFrames = Map<string, PreparedFrame>;

/** At most this many frames per photo are kept (a few px/D or Canny settings tried). */
const PREPARED_KEPT = 4;

/** `prepareFrame`, or the frame `cache` holds for the same inputs (`key` names how the
 *  pixels were turned before; the plan and the Canny thresholds complete it). */
export function preparedOnce(cache: PreparedFrames | undefined, key: string, make: () => PreparedFrame, plan: FramePlan, canny: CannySettings): PreparedFrame {
  if (!cache) return make();
  const full = JSON.stringify([key, plan.resized, plan.rotation, plan.size, plan.axisAligned, canny.low, canny.high]);
  const hit = cache.get(full);
  if (hit) return { ...hit, timings: { resize: 0, rotation: 0, canny: 0, distance_map: 0, photo_mask: 0 } };
  const frame = make();
  if (cache.size >= PREPARED_KEPT) cache.delete(cache.keys().next().value!);
  cache.set(full, frame);
  return frame;
}

/** Runs every per-image operation. All Mats are deleted before returning. */
export function prepareFrame(cv: OpenCv, rgb: Uint8Array, width: number, height: number, plan: FramePlan, canny: CannySettings = DEFAULT_CANNY): PreparedFrame {
  const mats: Mat[] = [];
  const keep = <T extends Mat>(m: T): T => (mats.push(m), m);
  const timings = { resize: 0, rotation: 0, canny: 0, distance_map: 0, photo_mask: 0 };
  let t = performance.now();
  const lap = (stage: keyof typeof timings) => {
    const now = performance.now();
    timings[stage] += now - t;
    t = now;
  };
  try {
    const src = keep(new cv.Mat(height, width, cv.CV_8UC3));
    src.data.set(rgb);
    const resized = keep(new cv.Mat());
    cv.resize(src, resized, new cv.Size(plan.resized[0], plan.resized[1]), 0, 0, cv.INTER_AREA); // Section 3.1
    lap('resize');
    const m = keep(cv.matFromArray(2, 3, cv.CV_64F, plan.rotation));
    const size = new cv.Size(plan.size[0], plan.size[1]);
    const work = keep(new cv.Mat());
    // A multiple of 90° with integer offsets maps pixel to pixel: nearest keeps it exact.
    cv.warpAffine(resized, work, m, size, plan.axisAligned ? cv.INTER_NEAREST : cv.INTER_LINEAR, cv.BORDER_CONSTANT, new cv.Scalar(0, 0, 0, 0));
    lap('rotation');
    const edges = keep(new cv.Mat());
    cv.Canny(work, edges, canny.low, canny.high, 3, true);
    lap('canny');
    const notEdges = keep(new cv.Mat());
    cv.bitwise_not(edges, notEdges);
    const dist = keep(new cv.Mat());
    // 5×5 mask: within a few hundredths of a pixel of the exact distance at these radii, and faster.
    cv.distanceTransform(notEdges, dist, cv.DIST_L2, 5);
    lap('distance_map');

    let validBytes = new Uint8Array(0);
    if (!plan.axisAligned) {
      // An angled frame brings in fill outside the photo: mark it, eroded because Canny
      // fires on the border between photo and fill and those pixels are not cable.
      const ones = keep(new cv.Mat(plan.resized[1], plan.resized[0], cv.CV_8UC1, new cv.Scalar(255)));
      const validRaw = keep(new cv.Mat());
      cv.warpAffine(ones, validRaw, m, size, cv.INTER_NEAREST, cv.BORDER_CONSTANT, new cv.Scalar(0));
      const valid = keep(new cv.Mat());
      const kernel = keep(cv.getStructuringElement(cv.MORPH_RECT, new cv.Size(5, 5)));
      cv.erode(validRaw, valid, kernel);
      if (!valid.data.every((v) => v !== 0)) validBytes = new Uint8Array(valid.data);
      lap('photo_mask');
    }
    return {
      width: plan.size[0],
      height: plan.size[1],
      rgb: new Uint8Array(work.data),
      edgeDist: new Float32Array(dist.data32F),
      valid: validBytes,
      edges: new Uint8Array(edges.data),
      timings,
    };
  } finally {
    for (const m of mats) m.delete();
  }
}
