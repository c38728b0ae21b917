// Free cables (issue 16): specs without a connector, validated field by field, and loose
// cables with loops and crossings followed from one start point each.

import { describe, expect, it } from 'vitest';
import { scoreResult } from '../web/src/contract/scoring.ts';
import type { FreeSpec } from '../web/src/contract/types.ts';
import { checkFreeSpecAgainstImage, ContractError, validateFreeSpec, validateHarnessSpec, validateSpec, validateTruth } from '../web/src/contract/validate.ts';
import { BEST_PIPELINE, estimateSpec } from '../web/src/engine/driver.ts';
import { loadCore, loadEngine } from '../web/src/engine/node.ts';
import { mmPerPx } from '../web/src/engine/preprocess.ts';

const good = () => ({
  version: 1,
  image: 'loops.jpg',
  cable_diameter_px: 9,
  mm_per_px: 0.21,
  cables: [
    { id: 'c1', label: 'red', color_rgb: [181, 49, 53], start_px: [412, 503.5], start_dir: [0.21, -0.98] },
    { id: 'c2', label: 'blue', color_rgb: [48, 99, 157], start_px: [30, 88], diameter_px: 12.5, length_mm: 600 },
  ],
});

function failure(mutate: (s: any) => void): ContractError {
  const s = good();
  mutate(s);
  try {
    validateSpec(s);
  } catch (e) {
    expect(e).toBeInstanceOf(ContractError);
    return e as ContractError;
  }
  throw new Error('accepted');
}

describe('free-cable specs', () => {
  it('takes the contract example and tells it from a harness spec', () => {
    const s = validateSpec(good()) as FreeSpec;
    expect('connector' in s).toBe(false);
    expect(s.cables[0]!.start_dir![0]).toBeCloseTo(0.21 / Math.hypot(0.21, 0.98));
    expect(s.cable_diameter_px).toBe(9);
  });

  it('takes the diameter in mm with mm_per_px', () => {
    const s = good() as any;
    delete s.cable_diameter_px;
    s.cable_diameter_mm = 1.89;
    expect(validateFreeSpec(s).cable_diameter_px).toBeCloseTo(9);
  });

  it.each([
    ['a missing start', (s: any) => delete s.cables[1].start_px, /cables\[1\]\.start_px: missing: a free cable is given by a point on one of its ends/],
    ['no diameter', (s: any) => delete s.cable_diameter_px, /cable_diameter_px: missing/],
    ['a diameter in mm without a scale', (s: any) => { delete s.cable_diameter_px; delete s.mm_per_px; s.cable_diameter_mm = 2; }, /mm_per_px: missing: cable_diameter_mm \(2 mm\) needs mm_per_px/],
    ['a diameter out of range', (s: any) => (s.cable_diameter_px = 0), /cable_diameter_px: must be greater than 0/],
    ['a huge diameter', (s: any) => (s.cable_diameter_px = 5000), /cable_diameter_px: must be at most 500/],
    ['a cable thinner than the smallest', (s: any) => (s.cables[1].diameter_px = 4), /cables\[1\]\.diameter_px: 4 px is under cable_diameter_px/],
    ['a start direction not of unit length', (s: any) => (s.cables[0].start_dir = [3, 4]), /cables\[0\]\.start_dir: must be a unit vector \(length 1\), got length 5/],
    ['a start direction not a pair', (s: any) => (s.cables[0].start_dir = [1]), /cables\[0\]\.start_dir: must be \[x, y\]/],
    ['start_on_border not a boolean', (s: any) => (s.cables[0].start_on_border = 'yes'), /cables\[0\]\.start_on_border: must be true or false/],
    ['length without a scale', (s: any) => delete s.mm_per_px, /cables\[1\]\.length_mm: needs mm_per_px/],
    ['a harness field', (s: any) => (s.cables[0].via_px = [[1, 2]]), /cables\[0\]\.via_px: is a harness field/],
    ['a duplicate id', (s: any) => (s.cables[1].id = 'c1'), /cables\[1\]\.id: "c1" is used twice/],
    ['no cables', (s: any) => (s.cables = []), /cables: must list at least one cable/],
  ])('names the field: %s', (_name, mutate, message) => {
    expect(failure(mutate).message).toMatch(message);
  });

  it('refuses a start off the photo', () => {
    const s = validateFreeSpec(good());
    expect(() => checkFreeSpecAgainstImage(s, 400, 600)).toThrow(/cables\[0\]\.start_px: \(412, 503.5\) is outside the 400×600 photo/);
    expect(() => checkFreeSpecAgainstImage(s, 1000, 1000)).not.toThrow();
  });
});

interface FreeSynth {
  synthesize_free(json: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void };
}

async function freeScene(config: Record<string, unknown>) {
  const core = (await loadCore()) as unknown as FreeSynth;
  const scene = core.synthesize_free(JSON.stringify(config));
  const desc = JSON.parse(scene.description_json()) as { harness: unknown; truth: unknown };
  const out = { photo: { width: scene.width, height: scene.height, rgb: scene.rgb(), orientation: 1 }, spec: validateFreeSpec(desc.harness), truth: validateTruth(desc.truth) };
  scene.free();
  return out;
}

describe('free cables, estimated', () => {
  it('follows loops, U-turns and crossings from one start each, each curve from its start', async () => {
    const deps = await loadEngine();
    // Three cables of three colours on a plain background, with loops (which cross the cable
    // itself: 6 self-crossings) and 9 crossings between them. The engine gets all three
    // cables of 18 of the scenes of seeds 1–40 of this config; this is one of them.
    const sc = await freeScene({ seed: 27, width: 720, height: 540, n_cables: 3, diameter_px: 10, loops: 1, u_turns: 0.5, from_border: 0 });
    const truth = sc.truth.cables as unknown as { id: string; self_crossings: number; crossings: number }[];
    expect(truth.some((c) => c.self_crossings > 0)).toBe(true);
    const { result } = estimateSpec(deps, sc.photo, sc.spec, { algorithm: 'fwp', critique: true, pxPerD: 4, pipeline: BEST_PIPELINE });
    expect(result.free_cables).toBe(true);
    const score = scoreResult(result, sc.truth, sc.spec.cable_diameter_px!);
    expect(score.correct).toBe(3);
    for (const c of result.cables) {
      const start = sc.spec.cables.find((k) => k.id === c.id)!.start_px;
      expect(Math.hypot(c.polyline[0]![0] - start[0], c.polyline[0]![1] - start[1])).toBeLessThan(sc.spec.cable_diameter_px!);
      // The contract's spacing: consecutive points at most one diameter apart.
      for (let i = 1; i < c.polyline.length; i++)
        expect(Math.hypot(c.polyline[i]![0] - c.polyline[i - 1]![0], c.polyline[i]![1] - c.polyline[i - 1]![1])).toBeLessThanOrEqual(sc.spec.cable_diameter_px! + 1e-6);
    }
  });

  it('fails a cable with nothing of its colour at its start, and estimates the others', async () => {
    const deps = await loadEngine();
    const sc = await freeScene({ seed: 3, width: 640, height: 480, n_cables: 2, diameter_px: 10, loops: 0, u_turns: 0, from_border: 0 });
    const spec = structuredClone(sc.spec);
    spec.cables.push({ id: 'ghost', color_rgb: [0, 255, 0], start_px: [5, 5] });
    const { result } = estimateSpec(deps, sc.photo, spec, { algorithm: 'fwp', critique: true, pxPerD: 4, pipeline: BEST_PIPELINE });
    const ghost = result.cables.find((c) => c.id === 'ghost')!;
    expect(ghost.status).toBe('failed');
    expect(ghost.polyline).toEqual([]);
    expect(ghost.error).toMatch(/no pixel of the cable's colour within one diameter of start_px/);
    expect(result.cables.filter((c) => c.status !== 'failed')).toHaveLength(2);
  });
});

describe('harness cables past the fan-out (free_tails, issue 16 item 2)', () => {
  it('follows a cable round its loop or U-turn by default, which the y(x) model alone never does', async () => {
    const deps = await loadEngine();
    const core = (await loadCore()) as unknown as { synthesize(json: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void } };
    // Four cables, each looping or turning back somewhere in the middle half of its run. Over
    // seeds 1–20 of this config the default gets 38 of the 80 cables and none with
    // `free_tails` off; this seed is one of those where it gets three of the four.
    const scene = core.synthesize(JSON.stringify({ seed: 8, width: 1000, height: 700, n_cables: 4, free_tails: 1, bend: 0.5, repeated_colors: false }));
    const desc = JSON.parse(scene.description_json()) as { harness: unknown; truth: unknown };
    const photo = { width: scene.width, height: scene.height, rgb: scene.rgb(), orientation: 1 };
    scene.free();
    const spec = validateHarnessSpec(desc.harness);
    const truth = validateTruth(desc.truth);
    expect((truth.cables as unknown as { free_tail: boolean }[]).every((c) => c.free_tail)).toBe(true);
    const d = spec.cable_diameter_mm / mmPerPx(spec);
    const run = (pipeline: typeof BEST_PIPELINE) => estimateSpec(deps, photo, spec, { algorithm: 'bwp', critique: true, pxPerD: 4, pipeline }).result;
    const on = run(BEST_PIPELINE);
    const score = scoreResult(on, truth, d);
    expect(score.correct).toBeGreaterThanOrEqual(3);
    // Each cable got right is marked where it left the model, on its own curve.
    for (const k of score.cables.filter((c) => c.correct)) {
      const c = on.cables.find((x) => x.id === k.id)!;
      expect(c.free_tail_from_px, k.id).toBeDefined();
      expect(Math.min(...c.polyline.map((p) => Math.hypot(p[0] - c.free_tail_from_px![0], p[1] - c.free_tail_from_px![1])))).toBeLessThan(d);
    }
    const off = run({ ...BEST_PIPELINE, second_opinions: { ...BEST_PIPELINE.second_opinions, free_tails: false } });
    expect(scoreResult(off, truth, d).correct).toBe(0);
    expect(off.cables.some((c) => c.free_tail_from_px)).toBe(false);
  });
});
