// Following free cables' start points in live mode (engine/start-track.ts and the core's
// start_tracking.rs, issue 17): a loose
// cable moved on the bench is looked for from its new end, not from where it was annotated.

import { beforeAll, describe, expect, it } from 'vitest';
import type { CableResult, FreeSpec, Vec2 } from '../web/src/contract/types.ts';
import { scoreResult } from '../web/src/contract/scoring.ts';
import { annotatedStarts, followStarts, withStarts } from '../web/src/engine/start-track.ts';
import { MAX_FRAME_MOTION_D, trackFrame } from '../web/src/engine/live.ts';
import { DEFAULT_OPTIONS, type CoreModule, type Photo } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { frameScene } from '../web/src/cli/synth-video.ts';
import { renderFrame } from './helpers/live.ts';

const [W, H, D] = [200, 140, 8];
const BENCH: [number, number, number] = [180, 178, 170];
const RED: [number, number, number] = [200, 40, 40];

/** A bench with one cable of diameter D along `line`, its start cut square (as the
 *  generator's cables end), in RGB. */
function frameWith(line: Vec2[]): Photo {
  const rgb = new Uint8Array(W * H * 3);
  for (let y = 0; y < H; y++)
    for (let x = 0; x < W; x++) {
      let near = Infinity;
      // Behind the square cut at the start: no cable.
      const cut = line.length > 1 && (x - line[0]![0]) * (line[1]![0] - line[0]![0]) + (y - line[0]![1]) * (line[1]![1] - line[0]![1]) < 0;
      for (let i = 1; i < line.length && !cut; i++) {
        const [a, b] = [line[i - 1]!, line[i]!];
        const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
        const u = Math.min(1, Math.max(0, ((x - a[0]) * dx + (y - a[1]) * dy) / (dx * dx + dy * dy)));
        near = Math.min(near, Math.hypot(x - a[0] - u * dx, y - a[1] - u * dy));
      }
      rgb.set(near <= D / 2 ? RED : BENCH, 3 * (y * W + x));
    }
  return { width: W, height: H, orientation: 1, rgb };
}

/** A gently bent cable from `start`, heading `angle` (radians), 110 px long, every 2 px. */
function cable(start: Vec2, angle: number): Vec2[] {
  return Array.from({ length: 56 }, (_, i) => {
    const a = angle + 0.004 * i;
    return [start[0] + 2 * i * Math.cos(a), start[1] + 2 * i * Math.sin(a)] as Vec2;
  });
}

const spec = (start: Vec2, onBorder = false): FreeSpec => ({
  version: 1,
  cable_diameter_px: D,
  cables: [{ id: 'c1', color_rgb: RED, start_px: start, start_dir: [1, 0], ...(onBorder ? { start_on_border: true } : {}) }],
});
const curve = (polyline: Vec2[], status: CableResult['status'] = 'ok') => new Map([['c1', { id: 'c1', polyline, status }]]);

describe('start tracking', () => {
  let core: CoreModule;
  beforeAll(async () => {
    core = (await loadEngine()).core;
  });

  // The head is sampled every D/2, so a tip is found to within about half a diameter.
  it("finds a cable's tip where the cable slid and turned", () => {
    const before = cable([40, 60], 0);
    // Slid by (9, −6) px and turned by 5° about its tip: within what a cable moves in a frame.
    const turn = (5 * Math.PI) / 180;
    const after = cable([49, 54], turn);
    const s = spec([40, 60]);
    const found = followStarts(core, frameWith(after), s, curve(before), annotatedStarts(s), MAX_FRAME_MOTION_D).c1!;
    expect(found.found).toBe(true);
    expect(Math.hypot(found.start_px[0] - 49, found.start_px[1] - 54)).toBeLessThanOrEqual(0.6 * D);
    // The start direction the spec gave turns with the cable.
    expect(Math.abs(Math.atan2(found.start_dir![1], found.start_dir![0]) - turn)).toBeLessThan((2.5 * Math.PI) / 180);
    // The next frame's spec starts there.
    expect(withStarts(s, { c1: found }).cables[0]!.start_px).toEqual(found.start_px);
  });

  it('does not slide the tip along the cable itself', () => {
    // The same straight cable, moved 6 px along itself: only the tip tells.
    const before = cable([40, 60], 0);
    const after = cable([46, 60], 0);
    const s = spec([40, 60]);
    const found = followStarts(core, frameWith(after), s, curve(before), annotatedStarts(s), MAX_FRAME_MOTION_D).c1!;
    expect(Math.abs(found.start_px[0] - 46)).toBeLessThanOrEqual(0.6 * D);
    expect(Math.abs(found.start_px[1] - 60)).toBeLessThanOrEqual(1);
  });

  it('keeps a border start on its side of the photo, where the cable now comes in', () => {
    const before = cable([-20, 60], 0.3);
    const after = cable([-20, 70], 0.3);
    const entry = (line: Vec2[]) => line.find((p) => p[0] >= 0)!;
    const s = spec(entry(before), true);
    const found = followStarts(core, frameWith(after), s, curve(before.filter((p) => p[0] >= 0)), annotatedStarts(s), MAX_FRAME_MOTION_D).c1!;
    expect(found.start_px[0]).toBe(0);
    expect(Math.abs(found.start_px[1] - entry(after)[1])).toBeLessThanOrEqual(2);
  });

  it('keeps the last start, and says so, where the cable is not in the frame', () => {
    const before = cable([40, 60], 0);
    const s = spec([40, 60]);
    const found = followStarts(core, frameWith([]), s, curve(before), annotatedStarts(s), MAX_FRAME_MOTION_D).c1!;
    expect(found.found).toBe(false);
    expect(found.start_px).toEqual([40, 60]);
  });

  it('keeps the last start of a cable the spec makes wider than the frame, and follows the others', () => {
    const before = cable([40, 60], 0);
    const s = spec([40, 60]);
    const wide: FreeSpec = { ...s, cables: [{ ...s.cables[0]!, id: 'c2', diameter_px: 300 }, s.cables[0]!] };
    const found = followStarts(core, frameWith(cable([46, 60], 0)), wide, new Map([...curve(before), ['c2', { id: 'c2', polyline: before, status: 'ok' as const }]]), annotatedStarts(wide), MAX_FRAME_MOTION_D);
    expect(found.c2).toMatchObject({ found: false, start_px: [40, 60] });
    expect(found.c1!.found).toBe(true);
  });

  it('renews its template only from a curve the critique called ok', () => {
    const before = cable([40, 60], 0);
    const s = spec([40, 60]);
    const first = followStarts(core, frameWith(before), s, curve(before), annotatedStarts(s), MAX_FRAME_MOTION_D);
    // A wrong curve (not ok), leaving the tip the other way: the template stays the cable's.
    const wrong: Vec2[] = Array.from({ length: 30 }, (_, i) => [40 - 2 * i, 60 + 2 * i]);
    const again = followStarts(core, frameWith(before), s, curve(wrong, 'uncertain'), first, MAX_FRAME_MOTION_D).c1!;
    expect(again.found).toBe(true);
    expect(Math.hypot(again.start_px[0] - 40, again.start_px[1] - 60)).toBeLessThanOrEqual(0.6 * D);
  });

  it('live mode follows loose cables moved on the bench better than from their annotated starts', async () => {
    // A development free-cable video's scene (seed 94), ten frames a third of the way in,
    // where the ends have moved by more than a diameter from frame 0.
    const deps = await loadEngine();
    const n = 60;
    const frames = Array.from({ length: 21 }, (_, k) => renderFrame<FreeSpec>(deps.core, { ...frameScene({ free: true }, k, n), seed: 94 }));
    const annotation = frames[0]!.harness;
    const options = { ...DEFAULT_OPTIONS, pxPerD: 4 };
    const follow = (followStartsToo: boolean) => {
      let previous: Map<string, CableResult> | null = null;
      let starts = null;
      let correct = 0;
      for (const [k, f] of frames.entries()) {
        const t = trackFrame(deps, f.photo, annotation, options, previous, null, followStartsToo ? starts : null);
        previous = new Map(t.output.result.cables.map((c) => [c.id, c]));
        starts = t.starts;
        if (k >= 11) correct += scoreResult({ ...t.output.result }, f.truth, f.truth.D_px).correct;
      }
      return correct;
    };
    const [followed, annotated] = [follow(true), follow(false)];
    expect(followed).toBeGreaterThan(annotated);
    expect(followed).toBeGreaterThanOrEqual(0.7 * 10 * annotation.cables.length);
  }, 120_000);
});
