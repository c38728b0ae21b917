// `occluder_check` (web/src/engine/occluders.ts) on frames drawn here: a bench, cables as
// bands of colour, a hand as a disc.
import { describe, expect, it } from 'vitest';
import type { Vec2 } from '../web/src/contract/types.ts';
import type { Photo } from '../web/src/engine/driver.ts';
import { benchLook, occludedCables } from '../web/src/engine/occluders.ts';
import { loadEngine } from '../web/src/engine/node.ts';

const { cv } = await loadEngine();

const [W, H, D] = [320, 200, 6];
const COLOURS: [number, number, number][] = [
  [200, 40, 40],
  [40, 160, 60],
  [40, 60, 200],
  [230, 200, 40],
];

/** A textured grey bench with four horizontal cables at `ys`, and a skin-coloured arm painted over them: down from the top
 *  edge, `hand` (x, y, radius) its rounded end. */
function frame(ys: number[], hand: [number, number, number] | null = null): Photo {
  const rgb = new Uint8Array(3 * W * H);
  for (let y = 0; y < H; y++)
    for (let x = 0; x < W; x++) {
      const i = 3 * (y * W + x);
      const grey = 110 + ((x * 7 + y * 13) % 11);
      let c: [number, number, number] = [grey, grey, grey];
      ys.forEach((cy, k) => {
        if (Math.abs(y - cy) <= D / 2) c = COLOURS[k]!;
      });
      if (hand && ((x - hand[0]) ** 2 + (y - hand[1]) ** 2 <= hand[2] ** 2 || (Math.abs(x - hand[0]) <= hand[2] && y <= hand[1]))) c = [225, 170, 140];
      rgb.set(c, i);
    }
  return { width: W, height: H, orientation: 1, rgb };
}

const curves = (ys: number[]) => ys.map((y, k) => ({ id: `c${k + 1}`, polyline: Array.from({ length: 33 }, (_, i): Vec2 => [i * 10, y]) }));
const ys = [60, 80, 100, 140];

describe('occluder_check', () => {
  const look = benchLook(frame(ys), curves(ys).map((c) => c.polyline), D, []);

  it('calls the cables a hand lies over occluded, and those clear of it not', () => {
    // An arm 8 D wide reaching down over c1 to c3, its end 5 D above c4.
    const covered = frame(ys, [160, 90, 24]);
    expect(occludedCables(cv, covered, look, curves(ys), [])).toEqual(['c1', 'c2', 'c3']);
  });

  it('sees no occluder where the cables moved and their curves with them', () => {
    const moved = ys.map((y) => y + 2 * D);
    expect(occludedCables(cv, frame(moved), look, curves(moved), [])).toEqual([]);
  });

  it('takes a cable the curves missed for a cable, not for an occluder', () => {
    // c4 moved 4 D down, its curve left where it was: the strip it changed is one cable wide.
    const moved = [...ys.slice(0, 3), ys[3]! + 4 * D];
    expect(occludedCables(cv, frame(moved), look, curves(ys), [])).toEqual([]);
  });

  it('leaves out what lies around a keep-out segment (the connector, which moves with the harness)', () => {
    const covered = frame(ys, [160, 90, 24]);
    const keepOut = [{ from: [100, 40] as Vec2, to: [220, 160] as Vec2, radius: 70 }];
    const lookKept = benchLook(frame(ys), curves(ys).map((c) => c.polyline), D, keepOut);
    expect(occludedCables(cv, covered, lookKept, curves(ys), keepOut)).toEqual([]);
  });

  it('judges nothing on a frame of another size than the annotated one', () => {
    const other = { ...frame(ys, [160, 90, 24]), width: W - 40 };
    expect(occludedCables(cv, { ...other, rgb: other.rgb.subarray(0, 3 * other.width * H) }, look, curves(ys), [])).toEqual([]);
  });
});
