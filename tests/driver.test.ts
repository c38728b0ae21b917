// The engine end to end through the driver, on small synthetic scenes with exact truth.

import { beforeAll, describe, expect, it } from 'vitest';
import { scoreResult } from '../web/src/contract/scoring.ts';
import { BEST_PIPELINE, decodePhoto, estimateHarness, PAPER_PIPELINE, pipelineWithout, REFINEMENTS, type EngineDeps, type PipelineOptions } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { mmPerPx } from '../web/src/engine/preprocess.ts';
import { renderScene } from './helpers/scenes.ts';

let deps: EngineDeps;
beforeAll(async () => {
  deps = await loadEngine();
});

const easy = { background: 'homogeneous', n_cables: 5, bend: 0.6, repeated_colors: false, seed: 11, colors: ['red', 'blue', 'green', 'yellow', 'black'] };

describe('the pipeline options', () => {
  const flags = (p: PipelineOptions) => JSON.parse(deps.core.refinement_flags(JSON.stringify(p))) as Record<string, boolean>;
  it('every change is on by default and off in the paper\'s method, by the core\'s names', () => {
    expect(Object.keys(flags(BEST_PIPELINE)).sort()).toEqual([...REFINEMENTS].sort());
    expect(Object.values(flags(BEST_PIPELINE)).every(Boolean)).toBe(true);
    expect(Object.values(flags(PAPER_PIPELINE)).some(Boolean)).toBe(false);
  });

  it('switching a change off takes the levels built on it along, and an unknown name is refused', async () => {
    expect(pipelineWithout(deps.core, ['local_fit']).output_curve.local_fit).toBe('off');
    expect(pipelineWithout(deps.core, ['local_fit_span']).output_curve.local_fit).toBe('fixed_span');
    expect(pipelineWithout(deps.core, ['deep_shadows']).segmentation.shading).toBe('rays');
    expect(pipelineWithout(deps.core, ['connected_candidates']).propagation.connectivity).toBe('off');
    expect(() => pipelineWithout(deps.core, ['local_fits'])).toThrow(/without: "local_fits" is not a refinement/);
    const sc = await renderScene(easy);
    const typo = { ...BEST_PIPELINE, segmentation: { ...BEST_PIPELINE.segmentation, shading: 'deeper' } } as unknown as PipelineOptions;
    expect(() => estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: false, pxPerD: 4, pipeline: typo })).toThrow(/unknown variant `deeper`/);
  });
});

describe('driver on synthetic scenes', () => {
  it.each([0, 90, 180, 270, 25])('finds every cable with the connector at %i°', async (angle) => {
    const sc = await renderScene({ ...easy, exit_angle_deg: angle, width: 560, height: 560 });
    const { result } = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: true, pxPerD: 4 });
    const score = scoreResult(result, sc.truth, sc.spec.cable_diameter_mm / mmPerPx(sc.spec));
    expect(result.cables.map((c) => c.id)).toEqual(sc.spec.cables.map((c) => c.id));
    // Polylines start at the connector, in original pixels, points at most one diameter apart.
    const d = sc.spec.cable_diameter_mm / mmPerPx(sc.spec);
    for (const c of result.cables) {
      for (let i = 1; i < c.polyline.length; i++)
        expect(Math.hypot(c.polyline[i]![0] - c.polyline[i - 1]![0], c.polyline[i]![1] - c.polyline[i - 1]![1])).toBeLessThanOrEqual(d);
    }
    // Orientation handling wrong would put every cable elsewhere: all but at most one are right.
    expect(score.correct).toBeGreaterThanOrEqual(4);
    expect(score.mean_error_d).toBeLessThan(0.5);
  });

  it.each([0, 90, 180, 270, 25])('corners swapped, cables reversed and exit side flipped (the same harness) give the same curves, connector at %i°', async (angle) => {
    const sc = await renderScene({ ...easy, exit_angle_deg: angle, width: 560, height: 560 });
    const mirrored = structuredClone(sc.spec);
    [mirrored.connector.first_corner, mirrored.connector.second_corner] = [mirrored.connector.second_corner, mirrored.connector.first_corner];
    mirrored.cables.reverse();
    mirrored.exit_side = mirrored.exit_side === 'left' ? 'right' : 'left';
    const d = sc.spec.cable_diameter_mm / mmPerPx(sc.spec);
    for (const algorithm of ['fwp', 'bwp'] as const) {
      const a = estimateHarness(deps, sc.photo, sc.spec, { algorithm, critique: true, pxPerD: 4 }).result;
      const b = estimateHarness(deps, sc.photo, mirrored, { algorithm, critique: true, pxPerD: 4 }).result;
      for (const c of a.cables) {
        const other = b.cables.find((k) => k.id === c.id)!;
        expect(other.status, `${algorithm} ${c.id}`).toBe(c.status);
        // Every point of one curve within D/4 of the other (`one_harness_one_result` makes them equal).
        const far = c.polyline.filter((p) => distanceToPolyline(p, other.polyline) > d / 4).length;
        expect(far, `${algorithm} ${c.id}: points farther than D/4`).toBe(0);
      }
    }
  });

  it('BWP finds the cables without following them from their starts', async () => {
    const sc = await renderScene(easy);
    const { result } = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4 });
    const score = scoreResult(result, sc.truth, sc.spec.cable_diameter_mm / mmPerPx(sc.spec));
    expect(score.correct).toBeGreaterThanOrEqual(3); // measured: 3 of 5 (see README, known BWP weaknesses)
    expect(score.mean_error_d).toBeLessThan(0.5);
  });

  it('excluded cables are not estimated; length_mm stops the estimate', async () => {
    const sc = await renderScene(easy);
    sc.spec.exclude = ['c2'];
    sc.spec.cables[0]!.length_mm = 30;
    const { result } = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: false, pxPerD: 4 });
    expect(result.cables.map((c) => c.id)).not.toContain('c2');
    const c1 = result.cables.find((c) => c.id === 'c1')!;
    let len = 0;
    for (let i = 1; i < c1.polyline.length; i++) len += Math.hypot(c1.polyline[i]![0] - c1.polyline[i - 1]![0], c1.polyline[i]![1] - c1.polyline[i - 1]![1]);
    const mm = len * mmPerPx(sc.spec);
    expect(mm).toBeGreaterThan(25);
    expect(mm).toBeLessThanOrEqual(31);
  });

  it('records the critique history per cable and reports progress per cable', async () => {
    const sc = await renderScene(easy);
    const seen: string[] = [];
    const iterations: { id: string; iteration: number; problem: string; action: string }[] = [];
    const { result } = estimateHarness(deps, sc.photo, sc.spec, {
      algorithm: 'bwp',
      critique: true,
      pxPerD: 3,
      onProgress: (p) => seen.push(`${p.done}/${p.total}`),
      onIteration: (p) => iterations.push(p),
    });
    expect(seen).toEqual(['1/5', '2/5', '3/5', '4/5', '5/5']);
    // Every iteration is reported as it ends, with the problem and action the history records.
    for (const c of result.cables) {
      const mine = iterations.filter((i) => i.id === c.id);
      expect(mine.map((i) => i.iteration)).toEqual(c.history!.map((_, k) => k + 1));
      expect(mine.map((i) => i.problem || null)).toEqual(c.history!.map((h) => h.problem));
      expect(mine.map((i) => i.action || null)).toEqual(c.history!.map((h) => h.action));
    }
    for (const c of result.cables) {
      expect(c.history!.length).toBe(c.iterations);
      expect(c.iterations).toBeGreaterThanOrEqual(1);
      expect(c.iterations).toBeLessThanOrEqual(6);
      if (c.status === 'ok') expect(c.history!.at(-1)!.problem).toBeNull();
    }
  });

  it('debug output carries masks, skeletons and the frame for the app', async () => {
    const sc = await renderScene(easy);
    const out = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: false, pxPerD: 4, debug: true });
    const d = out.debug!;
    expect(d.cables).toHaveLength(5);
    expect(d.cables[0]!.iterations[0]!.mask_runs.length).toBeGreaterThan(10);
    expect(d.cables[0]!.iterations[0]!.windows.length).toBeGreaterThan(10);
    expect(d.edges.length).toBe(d.plan.size[0] * d.plan.size[1]);
  });

  it('a photo estimated again reuses its prepared frame, with the same result, and another setting prepares its own', async () => {
    const sc = await renderScene({ ...easy, exit_angle_deg: 25 });
    const prepared = new Map();
    const untimed = (r: ReturnType<typeof estimateHarness>['result']) => r.cables.map(({ elapsed_ms: _t, ...rest }) => rest);
    const fresh = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4 }).result;
    const first = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4, prepared }).result;
    const again = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: true, pxPerD: 4, prepared, debug: true });
    expect(prepared.size).toBe(1);
    expect(first.timings_ms!.resize).toBeGreaterThan(0);
    expect(again.result.timings_ms!.resize).toBe(0);
    expect(untimed(first)).toEqual(untimed(fresh));
    expect(untimed(again.result)).toEqual(untimed(estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: true, pxPerD: 4 }).result));
    // The debug edges are a copy: handing them away leaves the kept frame whole.
    structuredClone(again.debug!.edges, { transfer: [again.debug!.edges.buffer] });
    expect(untimed(estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: true, pxPerD: 4, prepared }).result)).toEqual(untimed(again.result));
    estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 3, prepared });
    expect(prepared.size).toBe(2);
  });

  it('the same input gives the same result', async () => {
    const sc = await renderScene(easy);
    const a = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4 }).result;
    const b = estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4 }).result;
    // Everything but the timing is identical.
    const untimed = (r: typeof a) => r.cables.map(({ elapsed_ms: _t, ...rest }) => rest);
    expect(untimed(a)).toEqual(untimed(b));
    expect(a.cables.every((c) => typeof c.elapsed_ms === 'number' && c.elapsed_ms >= 0)).toBe(true);
  });

  it('cancellation stops between cables', async () => {
    const sc = await renderScene(easy);
    let n = 0;
    expect(() =>
      estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: false, pxPerD: 4, shouldCancel: () => n++ >= 2 }),
    ).toThrow(/cancelled/);
  });

  it('refuses px/D outside 2–8 and clicks outside the photo with a named field', async () => {
    const sc = await renderScene(easy);
    expect(() => estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 9 })).toThrow(/px_per_d: must be between 2 and 8, got 9/);
    sc.spec.connector.first_corner = [-5, 10];
    expect(() => estimateHarness(deps, sc.photo, sc.spec, { algorithm: 'bwp', critique: true, pxPerD: 4 })).toThrow(/connector\.first_corner: \(-5, 10\) is outside/);
  });
});

/** Inserts an EXIF APP1 segment with the given orientation right after the JPEG SOI marker. */
function withExifOrientation(jpeg: Uint8Array, orientation: number): Uint8Array {
  const tiff = [0x4d, 0x4d, 0, 0x2a, 0, 0, 0, 8, 0, 1, 0x01, 0x12, 0, 3, 0, 0, 0, 1, 0, orientation, 0, 0, 0, 0, 0, 0];
  const payload = [0x45, 0x78, 0x69, 0x66, 0, 0, ...tiff];
  const len = payload.length + 2;
  const seg = [0xff, 0xe1, len >> 8, len & 0xff, ...payload];
  return new Uint8Array([...jpeg.slice(0, 2), ...seg, ...jpeg.slice(2)]);
}

describe('decoding', () => {
  it('applies EXIF orientation 8 (the shared photos): displayed frame is rotated 90° counter-clockwise', async () => {
    const core = deps.core as unknown as { encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array };
    // A 4×2 image, left half red, right half blue.
    const rgb = new Uint8Array(4 * 2 * 3);
    for (let y = 0; y < 2; y++) for (let x = 0; x < 4; x++) rgb.set(x < 2 ? [255, 0, 0] : [0, 0, 255], 3 * (y * 4 + x));
    const plain = decodePhoto(deps.core, core.encode_jpeg(4, 2, rgb, 100));
    expect([plain.width, plain.height, plain.orientation]).toEqual([4, 2, 1]);
    const rotated = decodePhoto(deps.core, withExifOrientation(core.encode_jpeg(4, 2, rgb, 100), 8));
    expect([rotated.width, rotated.height, rotated.orientation]).toEqual([2, 4, 8]);
    // Orientation 8: stored right side ends up on top.
    expect(rotated.rgb[2]).toBeGreaterThan(200); // top-left pixel is blue
    expect(rotated.rgb[3 * (3 * 2)]).toBeGreaterThan(200); // bottom-left pixel is red
  });

  it('refuses a corrupt or non-image file with a sentence', () => {
    expect(() => decodePhoto(deps.core, new TextEncoder().encode('not an image at all'))).toThrow(/cannot decode the image: not an image this app reads/);
    expect(() => decodePhoto(deps.core, new Uint8Array(0))).toThrow(/empty/);
  });
});

function distanceToPolyline(p: [number, number], pl: [number, number][]): number {
  let best = Infinity;
  for (let i = 0; i + 1 < pl.length; i++) {
    const [a, b] = [pl[i]!, pl[i + 1]!];
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy || 1)));
    best = Math.min(best, Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy));
  }
  return pl.length === 1 ? Math.hypot(p[0] - pl[0]![0], p[1] - pl[0]![1]) : best;
}
