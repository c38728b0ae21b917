import { describe, expect, it } from 'vitest';
import type { HarnessSpec, Vec2 } from '../web/src/contract/types.ts';
import { applyAffine, densify, exitDirection, flipRows, flipsRows, invertAffine, mmPerPx, moveSpecPoints, planFrame, quarterTurnAffine, quarterTurns, rowFlipAffine, startPoints } from '../web/src/engine/preprocess.ts';
import { loadCore } from '../web/src/engine/node.ts';

function spec(first: Vec2, second: Vec2, extra: Partial<HarnessSpec> = {}): HarnessSpec {
  return {
    version: 1,
    connector: { first_corner: first, second_corner: second, width_mm: 20 },
    cable_diameter_mm: 1,
    cables: [
      { id: 'a', color_rgb: [0, 0, 0], length_mm: 100 },
      { id: 'b', color_rgb: [255, 0, 0], offset_mm: 5 },
      { id: 'c', color_rgb: [0, 255, 0], start_px: [130, 150] },
    ],
    ...extra,
  };
}

describe('Section 3.1 preprocessing', () => {
  it('mm per pixel comes from the connector edge and its width', () => {
    expect(mmPerPx(spec([100, 300], [100, 100]))).toBeCloseTo(0.1, 12);
  });

  it('start points: i/(n+1) along the edge, offset_mm, or the clicked point', () => {
    const s = startPoints(spec([100, 300], [100, 100]));
    expect(s.get('a')).toEqual([100, 250]); // 1/4 of 200 px from first_corner
    expect(s.get('b')![1]).toBeCloseTo(250, 9); // 5 mm = 50 px
    expect(s.get('c')).toEqual([130, 150]);
  });

  it.each([
    ['connector on the left', [100, 300], [100, 100], [1, 0]],
    ['connector on the right', [500, 100], [500, 300], [-1, 0]],
    ['connector at the top', [100, 50], [300, 50], [0, 1]],
    ['connector at the bottom', [300, 450], [100, 450], [0, -1]],
  ] as [string, Vec2, Vec2, Vec2][])('%s: cables leave on the right-hand side', (_n, a, b, dir) => {
    expect(exitDirection(spec(a, b))).toEqual(dir);
    const plan = planFrame(spec(a, b), 640, 480, 4);
    expect(plan.axisAligned).toBe(true);
    // The exit direction maps to +x in the working frame.
    const p0 = applyAffine(plan.toWorking, a);
    const p1 = applyAffine(plan.toWorking, [a[0] + dir[0] * 10, a[1] + dir[1] * 10]);
    expect(p1[0] - p0[0]).toBeGreaterThan(0);
    expect(Math.abs(p1[1] - p0[1])).toBeLessThan(1e-9);
  });

  it('exit_side "left" flips the direction', () => {
    expect(exitDirection(spec([100, 300], [100, 100], { exit_side: 'left' }))).toEqual([-1, 0]);
  });

  it('an angled connector: its edge is one column of the working frame, and the map inverts exactly', () => {
    const plan = planFrame(spec([100, 300], [200, 127]), 640, 480, 4);
    expect(plan.axisAligned).toBe(false);
    const a = applyAffine(plan.toWorking, [100, 300]);
    const b = applyAffine(plan.toWorking, [200, 127]);
    expect(a[0]).toBeCloseTo(b[0], 9);
    expect(a[0]).toBeCloseTo(plan.xConnector, 9);
    const inv = invertAffine(plan.toWorking);
    const back = applyAffine(inv, applyAffine(plan.toWorking, [321.5, 42.25]));
    expect(back[0]).toBeCloseTo(321.5, 9);
    expect(back[1]).toBeCloseTo(42.25, 9);
  });

  it('the resize gives px/D pixels per diameter', () => {
    const s = spec([100, 300], [100, 100]); // 10 px per mm, D = 1 mm = 10 px
    const plan = planFrame(s, 640, 480, 4);
    expect(plan.dPx).toBeCloseTo(10, 9);
    expect(plan.resized).toEqual([256, 192]);
    const p = applyAffine(plan.toWorking, [300, 200]);
    const q = applyAffine(plan.toWorking, [310, 200]); // one diameter further
    expect(q[0] - p[0]).toBeCloseTo(4, 9);
  });

  it('the working frame is cropped to the reach of length_mm', () => {
    const s = spec([10, 300], [10, 100], { cables: [{ id: 'a', color_rgb: [0, 0, 0], length_mm: 20 }] });
    const plan = planFrame(s, 2000, 480, 4); // 20 mm = 200 px = 80 working px
    expect(plan.size[0]).toBeLessThan(110);
    expect(planFrame({ ...s, cables: [{ id: 'a', color_rgb: [0, 0, 0] }] }, 2000, 480, 4).size[0]).toBeGreaterThan(790);
  });

  it('densify keeps consecutive points at most the step apart', () => {
    const d = densify([[0, 0], [10, 0], [10, 3]], 2);
    expect(d.length).toBe(8);
    for (let i = 1; i < d.length; i++) expect(Math.hypot(d[i]![0] - d[i - 1]![0], d[i]![1] - d[i - 1]![1])).toBeLessThanOrEqual(2 + 1e-9);
  });
});

describe('quarter_turn_first', () => {
  it('turns the photo so that the exit direction lies within ±45° of +x, and maps points like the pixels', async () => {
    const core = await loadCore();
    const base: HarnessSpec = { version: 1, connector: { first_corner: [10, 10] as Vec2, second_corner: [10, 60] as Vec2, width_mm: 10 }, cable_diameter_mm: 1, exit_side: 'right' as const, cables: [{ id: 'a', color_rgb: [1, 2, 3] as [number, number, number] }] };
    // first → second points down; exit side right of it is −x (left in the image): two turns.
    expect(quarterTurns(base)).toBe(2);
    expect(quarterTurns({ ...base, exit_side: 'left' })).toBe(0);
    const [w, h] = [5, 3];
    const rgb = new Uint8Array(w * h * 3).map((_, i) => i);
    for (const turns of [1, 2, 3]) {
      const t = { rgb: core.turn_quarters(rgb, w, h, turns), width: turns % 2 ? h : w };
      const m = quarterTurnAffine(turns, w, h);
      for (let y = 0; y < h; y++)
        for (let x = 0; x < w; x++) {
          const [x2, y2] = applyAffine(m, [x, y]);
          expect([...t.rgb.subarray((y2 * t.width + x2) * 3, (y2 * t.width + x2) * 3 + 3)]).toEqual([...rgb.subarray((y * w + x) * 3, (y * w + x) * 3 + 3)]);
        }
    }
  });
});

describe('mirror_canonical', () => {
  const [w, h] = [40, 30];
  const spec = (colours: [number, number, number][]): HarnessSpec => ({
    version: 1,
    connector: { first_corner: [5, 4] as Vec2, second_corner: [7, 25] as Vec2, width_mm: 10 },
    cable_diameter_mm: 1,
    exit_side: 'left' as const,
    cables: colours.map((c, i) => ({ id: `c${i}`, color_rgb: c })),
  });
  const photo = (seed: number) => new Uint8Array(w * h * 3).map((_, i) => (i * 7919 + seed * 104729) % 251);
  const flip = rowFlipAffine(h);

  it('flips exactly one of a photo and its mirror image, by the colours across the connector', async () => {
    const core = await loadCore();
    const s = spec([[200, 0, 0], [0, 200, 0], [0, 0, 200]]);
    const rgb = photo(1);
    const decision = flipsRows(s, () => core.row_brightness_moment(rgb, w, h));
    expect(flipsRows(moveSpecPoints(s, flip), () => core.row_brightness_moment(flipRows(rgb, w, h), w, h))).toBe(!decision);
    // The colours read backwards give the other answer whatever the photo.
    expect(flipsRows(spec([[0, 0, 200], [0, 200, 0], [200, 0, 0]]), () => core.row_brightness_moment(rgb, w, h))).toBe(!decision);
  });

  it('decides a palindrome of colours by the photo, again opposite for the mirror image', async () => {
    const core = await loadCore();
    const s = spec([[200, 0, 0], [0, 200, 0], [200, 0, 0]]);
    for (const seed of [1, 2, 3, 4]) {
      const rgb = photo(seed);
      expect(flipsRows(moveSpecPoints(s, flip), () => core.row_brightness_moment(flipRows(rgb, w, h), w, h))).toBe(!flipsRows(s, () => core.row_brightness_moment(rgb, w, h)));
    }
  });

  it('maps points like the pixels, and the mirrored spec keeps its cables on the same side', () => {
    const rgb = photo(5);
    const f = flipRows(rgb, w, h);
    const [x, y] = [11, 7];
    const [x2, y2] = applyAffine(flip, [x, y]);
    expect([...f.subarray((y2 * w + x2) * 3, (y2 * w + x2) * 3 + 3)]).toEqual([...rgb.subarray((y * w + x) * 3, (y * w + x) * 3 + 3)]);
    const s = spec([[1, 2, 3]]);
    const m = moveSpecPoints(s, flip);
    expect(m.exit_side).toBe('right');
    const [ex, ey] = exitDirection(s);
    const [mx, my] = exitDirection(m);
    expect([mx, my]).toEqual([ex, -ey]);
  });
});
