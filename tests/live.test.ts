// Live mode's tracking (engine/live.ts, issue 17): a frame is estimated fast, and only the
// cables that are not ok or that jumped away from the previous frame's curve get the full
// critique.

import { describe, expect, it } from 'vitest';
import type { CableResult, HarnessSpec, TruthFile, Vec2 } from '../web/src/contract/types.ts';
import { scoreResult } from '../web/src/contract/scoring.ts';
import { departs, MAX_FRAME_MOTION_D, trackFrame } from '../web/src/engine/live.ts';
import { followConnector, hiddenStarts, startConnectorTrack } from '../web/src/engine/connector-track.ts';
import { DEFAULT_OPTIONS, estimateSpec, type EngineKept, type Photo } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { frameScene, handAt, type VideoHand } from '../web/src/cli/synth-video.ts';
import { pickedOn, readVideoTruth, renderFrame } from './helpers/live.ts';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

async function videoFrame(k: number, n = 60): Promise<{ photo: Photo; spec: HarnessSpec; truth: TruthFile & { D_px: number } }> {
  const { photo, harness, truth } = renderFrame((await loadEngine()).core, { ...frameScene({}, k, n), seed: 5 });
  return { photo, spec: harness, truth };
}

/** How far `p` lies outside the arm (a capsule `width_px` wide from `from` to `to`), px;
 *  negative inside it. */
function capsuleGap(p: Vec2, hand: { from: number[]; to: number[]; width_px: number }): number {
  const [a, b] = [hand.from, hand.to] as [Vec2, Vec2];
  const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
  const t = Math.min(1, Math.max(0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)));
  return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy) - hand.width_px / 2;
}

const lengthOf = (l: Vec2[]) => l.slice(1).reduce((sum, p, i) => sum + Math.hypot(p[0] - l[i]![0], p[1] - l[i]![1]), 0);

describe('live tracking', () => {
  it('departs: whether a curve left its prior by more than a limit, over the stretch the prior covers', () => {
    const prior: [number, number][] = [[0, 0], [40, 0], [100, 0]];
    expect(departs([[0, 0], [50, 3], [100, 0]], prior, 2.9)).toBe(true);
    expect(departs([[0, 0], [50, 3], [100, 0]], prior, 3.1)).toBe(false);
    // Longer than the prior: the part beyond its length does not count.
    expect(departs([[0, 0], [100, 0], [150, 40]], prior, 0.5)).toBe(false);
    // A curve that doubles back is compared with the whole prior, not only the segment near its last point.
    expect(departs([[90, 1], [10, 1], [95, 1]], prior, 1.5)).toBe(false);
    expect(departs([[90, 1], [10, 5], [95, 1]], prior, 1.5)).toBe(true);
    expect(departs([], prior, 10)).toBe(true);
  });

  it('departs agrees with the definition (the largest distance of a point to the whole prior) on random curves', () => {
    let seed = 7;
    const random = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    const walk = (n: number, [x, y]: [number, number]) => Array.from({ length: n }, () => [(x += 4 + 4 * random()), (y += 8 * (random() - 0.5))] as [number, number]);
    const toSegment = (p: [number, number], a: [number, number], b: [number, number]) => {
      const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
      const t = Math.min(1, Math.max(0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy || 1)));
      return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
    };
    const length = (c: [number, number][]) => c.slice(1).reduce((s, q, i) => s + Math.hypot(q[0] - c[i]![0], q[1] - c[i]![1]), 0);
    const outcomes = { departed: 0, stayed: 0 };
    for (let k = 0; k < 200; k++) {
      const prior = walk(10 + Math.floor(30 * random()), [0, 0]);
      // A curve near the prior (sometimes doubling back on itself), sometimes jumping away in places.
      const curve = prior.flatMap((p, i) => {
        const q: [number, number] = [p[0] + 3 * (random() - 0.5), p[1] + 3 * (random() - 0.5) + (random() < 0.05 ? 12 : 0)];
        return i % 7 === 3 && random() < 0.3 ? [q, prior[Math.max(0, i - 3)]!] : [q];
      });
      const limit = 1 + 4 * random();
      let arc = 0;
      let worst = 0;
      for (let i = 0; i < curve.length; i++) {
        if (i > 0) arc += Math.hypot(curve[i]![0] - curve[i - 1]![0], curve[i]![1] - curve[i - 1]![1]);
        if (arc > length(prior)) break;
        worst = Math.max(worst, Math.min(...prior.slice(1).map((b, j) => toSegment(curve[i]!, prior[j]!, b))));
      }
      if (Math.abs(worst - limit) < 1e-9) continue;
      expect(departs(curve, prior, limit)).toBe(worst > limit);
      outcomes[worst > limit ? 'departed' : 'stayed']++;
    }
    expect(Math.min(outcomes.departed, outcomes.stayed)).toBeGreaterThan(40);
  });

  it('the second pass over a frame takes over the first pass\'s memo: no colour evidence or palette again, the same curves as without it', async () => {
    const deps = await loadEngine();
    const { photo, spec } = await videoFrame(12);
    const kept: EngineKept = {};
    try {
      const options = { ...DEFAULT_OPTIONS, profile: true, prepared: new Map() };
      estimateSpec(deps, photo, spec, { ...options, critique: false, kept });
      const again = estimateSpec(deps, photo, { ...spec, exclude: ['c1', 'c2', 'c4', 'c5', 'c6'] }, { ...options, kept });
      expect(again.stageCalls?.colour_evidence ?? 0).toBe(0);
      expect(again.stageCalls?.background_palette ?? 0).toBe(0);
      const fresh = estimateSpec(deps, photo, { ...spec, exclude: ['c1', 'c2', 'c4', 'c5', 'c6'] }, { ...DEFAULT_OPTIONS, profile: true });
      expect(fresh.stageCalls?.colour_evidence).toBeGreaterThan(0);
      expect(again.result.cables.map((c) => [c.id, c.status, c.polyline])).toEqual(fresh.result.cables.map((c) => [c.id, c.status, c.polyline]));
      // Another photo's engine does not hand its memo over.
      const other = await videoFrame(40);
      const elsewhere = estimateSpec(deps, other.photo, spec, { ...DEFAULT_OPTIONS, profile: true, kept });
      expect(elsewhere.stageCalls?.colour_evidence).toBeGreaterThan(0);
    } finally {
      kept.engine?.free();
    }
  }, 60_000);

  it('a frame is followed with the fast pass alone, and a cable that jumped away from its prior is estimated again', async () => {
    const deps = await loadEngine();
    const { photo, spec, truth } = await videoFrame(40);
    const first = trackFrame(deps, photo, spec, DEFAULT_OPTIONS, null);
    expect(first.lost).toEqual([]);
    expect(first.output.result.critique).toBe(false);
    expect(scoreResult(first.output.result, truth, truth.D_px).correct).toBe(spec.cables.length);
    // The same frame with c3's prior moved 10 D away: c3 alone gets the critique, and is still right.
    const moved = new Map<string, CableResult>(first.output.result.cables.map((c) => [c.id, c]));
    const c3 = moved.get('c3')!;
    moved.set('c3', { ...c3, polyline: c3.polyline.map(([x, y]) => [x, y + (MAX_FRAME_MOTION_D + 7) * truth.D_px]) });
    const again = trackFrame(deps, photo, spec, DEFAULT_OPTIONS, moved);
    expect(again.lost).toEqual(['c3']);
    expect(again.output.result.critique).toBe(true);
    expect(scoreResult(again.output.result, truth, truth.D_px).correct).toBe(spec.cables.length);
    // A cable the frame before left uncertain stays lost: straight to the full estimation,
    // the others fast, every cable in the result in the spec's order.
    const unsure = new Map(moved);
    unsure.set('c3', { ...c3, status: 'uncertain' });
    const straight = trackFrame(deps, photo, spec, DEFAULT_OPTIONS, unsure);
    expect(straight.lost).toEqual(['c3']);
    expect(straight.output.result.cables.map((c) => c.id)).toEqual(spec.cables.map((c) => c.id));
    expect(straight.output.result.cables.find((c) => c.id === 'c3')!.status).toBe('ok');
    expect(scoreResult(straight.output.result, truth, truth.D_px).correct).toBe(spec.cables.length);
    // Without the critique nothing is estimated again.
    expect(trackFrame(deps, photo, spec, { ...DEFAULT_OPTIONS, critique: false }, unsure).lost).toEqual([]);
  }, 60_000);
});

describe('following the connector (connector-track.ts)', () => {
  const n = 60;
  const slid = async (k: number) => renderFrame((await loadEngine()).core, { ...frameScene({ slide_mm: 16 }, k, n), seed: 5 });
  // Development seed 121: an arm reaching in over the connector between frames 15 and 45.
  const hand = { from: [-80, 420], to: [60, 180], width_px: 80, frames: [15, 45] };
  const handOver = async (k: number) => renderFrame((await loadEngine()).core, { ...frameScene({ hand }, k, n), seed: 121 });

  it('finds the slid connector in every frame within a tenth of a diameter, and a static one where it was annotated', async () => {
    const deps = await loadEngine();
    const first = await slid(0);
    let track = startConnectorTrack(deps.cv, first.photo, first.harness)!;
    expect(track.shift).toEqual([0, 0]);
    for (let k = 1; k <= 20; k++) {
      const { photo, harness } = await slid(k);
      track = followConnector(deps.cv, photo, track, first.harness);
      const truth = [0, 1].map((i) => harness.connector.first_corner[i]! - first.harness.connector.first_corner[i]!);
      expect(track.found, `frame ${k}`).toBe(true);
      // Within a tenth of a diameter (D is 6 px here).
      expect(Math.hypot(track.shift[0] - truth[0]!, track.shift[1] - truth[1]!), `frame ${k}: ${track.shift} against ${truth}`).toBeLessThan(0.6);
    }
    // The bundled video's connector stays put, while its cables sway: it stays put.
    const still = await videoFrame(0);
    let fixed = startConnectorTrack(deps.cv, still.photo, still.spec)!;
    for (const k of [10, 25, 40]) {
      fixed = followConnector(deps.cv, (await videoFrame(k)).photo, fixed, still.spec);
      expect(Math.hypot(...fixed.shift)).toBeLessThan(0.05);
    }
    // A frame without the connector (the template's patch painted over): not found, the last shift kept.
    const blank = { ...still.photo, rgb: new Uint8Array(still.photo.rgb.length).fill(128) };
    const lost = followConnector(deps.cv, blank, { ...fixed, shift: [3, -2] }, still.spec);
    expect(lost).toMatchObject({ found: false, shift: [3, -2] });
  }, 60_000);

  it('keeps a still connector where it is while a hand reaches over part of it and away again', async () => {
    // The rest of a half-covered connector fits a place slid along the row of cables (by 32 px
    // here, frame 22, without the motion cost); the nearest of places that fit alike wins.
    const deps = await loadEngine();
    const first = await handOver(0);
    let track = startConnectorTrack(deps.cv, first.photo, first.harness)!;
    for (let k = 16; k <= 46; k += 2) {
      track = followConnector(deps.cv, (await handOver(k)).photo, track, first.harness);
      expect(Math.hypot(...track.shift), `frame ${k}: ${track.shift}`).toBeLessThan(1);
    }
    expect(track.found).toBe(true);
  }, 60_000);

  it('keeps a connector whose colours repeat where it is while a hand covers one end of it (connector_cells)', async () => {
    // Matched whole, the uncovered rest of the template fits a place one repeat of the colours
    // along (31.7 px at frames 27–35 on this video, development seed 125), better than the half-
    // covered true place; matched as cells, a covered cell counting as nothing, it stays (found,
    // or kept where it was while too much of it is covered).
    const deps = await loadEngine();
    const overOneEnd = { from: [-80, -40], to: [35, 175], width_px: 60, frames: [15, 45] };
    const frame = (k: number) => renderFrame(deps.core, { ...frameScene({ hand: overOneEnd }, k, n), seed: 125 });
    const first = frame(0);
    let track = startConnectorTrack(deps.cv, first.photo, first.harness)!;
    for (let k = 20; k <= 40; k += 2) {
      track = followConnector(deps.cv, frame(k).photo, track, first.harness);
      expect(Math.hypot(...track.shift), `frame ${k}: ${track.shift}`).toBeLessThan(1);
    }
    expect(track.found).toBe(true);
  }, 60_000);

  it('does not lag a pitch behind a sliding connector when frames are skipped, as a loaded browser does (connector_cells)', async () => {
    // Every third frame of the e2e test's slid video: the best half of the cells alone (the
    // connector's ends left out) let a place one cable's pitch behind score alike, and the
    // motion cost kept it there (10.7 px).
    const deps = await loadEngine();
    const render = (k: number) => renderFrame(deps.core, { ...frameScene({ slide_mm: 16, motion_cycles: 0.5 }, k, n), seed: 5 });
    const first = render(0);
    let track = startConnectorTrack(deps.cv, first.photo, first.harness)!;
    for (let k = 3; k < n; k += 3) {
      const { photo, harness } = render(k);
      track = followConnector(deps.cv, photo, track, first.harness);
      const truth = [0, 1].map((i) => harness.connector.first_corner[i]! - first.harness.connector.first_corner[i]!);
      expect(Math.hypot(track.shift[0] - truth[0]!, track.shift[1] - truth[1]!), `frame ${k}`).toBeLessThan(1);
    }
  }, 60_000);

  it('calls a start hidden where a hand lies over it, and no other: not beside the hand, not while the cables sway (start_visibility)', async () => {
    const deps = await loadEngine();
    const starts = (t: TruthFile) => t.cables.map((c) => ({ id: c.id, polyline: c.polyline }));
    const follow = (config: Record<string, unknown>, seed: number, frames: number[]) => {
      const render = (k: number) => renderFrame(deps.core, { ...frameScene(config, k, n), seed });
      const first = render(0);
      let track = startConnectorTrack(deps.cv, first.photo, first.harness)!;
      const out: { truth: TruthFile & { D_px: number }; hidden: string[] }[] = [];
      // Frame after frame, as live mode follows the connector.
      for (let k = 1; k <= Math.max(...frames); k++) {
        const { photo, truth } = render(k);
        track = followConnector(deps.cv, photo, track, first.harness);
        // The true curves stand for the estimates: which starts does the frame show?
        if (frames.includes(k)) out.push({ truth, hidden: hiddenStarts(photo, track, first.harness, starts(truth)) });
      }
      return out;
    };
    // Development seed 121: the hand reaching over the connector (frame 21) and at full reach
    // (frame 30). A start deeper under it than its patch and search reach (3 D) is hidden; one
    // farther than that from it is not.
    const seen = follow({ hand }, 121, [21, 30]);
    let [under, clear] = [0, 0];
    for (const { truth, hidden } of seen) {
      const [a, b] = [hand.from, (truth as unknown as { scene: { hand: { to: number[] } } }).scene.hand.to];
      const fromArm = (p: number[]) => {
        const [dx, dy] = [b[0]! - a[0]!, b[1]! - a[1]!];
        const t = Math.max(0, Math.min(1, ((p[0]! - a[0]!) * dx + (p[1]! - a[1]!) * dy) / (dx * dx + dy * dy)));
        return Math.hypot(p[0]! - a[0]! - t * dx, p[1]! - a[1]! - t * dy) - hand.width_px / 2;
      };
      for (const c of truth.cables) {
        const depth = fromArm(c.polyline[0]!) / truth.D_px;
        if (depth < -3) expect(hidden, `${c.id}, ${depth.toFixed(1)} D under the hand`).toContain(c.id);
        if (depth > 3) expect(hidden, `${c.id}, ${depth.toFixed(1)} D from the hand`).not.toContain(c.id);
        under += depth < -3 ? 1 : 0;
        clear += depth > 3 ? 1 : 0;
      }
    }
    expect([under, clear].every((k) => k > 0), `${under} under, ${clear} clear`).toBe(true);
    // The bundled video's swaying cables.
    for (const f of follow({}, 5, [10, 25])) expect(f.hidden).toEqual([]);
  }, 60_000);

  it('does not call the starts of a turned harness hidden, where the connector\'s shift does not follow the turn (start_visibility)', async () => {
    // Held out once (seed 17): without the turns searched, c1's start was hidden from frame 10,
    // the harness turned 8° there.
    const deps = await loadEngine();
    const render = (k: number) => renderFrame(deps.core, { ...frameScene({ turn_deg: 24, background: 'wood', n_cables: 7 }, k, n), seed: 17 });
    const first = render(0);
    let tracked = trackFrame(deps, first.photo, first.harness, DEFAULT_OPTIONS, null);
    for (let k = 1; k <= 13; k++) {
      const previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      tracked = trackFrame(deps, render(k).photo, first.harness, DEFAULT_OPTIONS, previous, tracked.connector);
      expect(tracked.hidden, `frame ${k}`).toEqual([]);
    }
  }, 120_000);

  it('reports a cable whose start a hand covers as start_hidden and not ok in live mode', async () => {
    const deps = await loadEngine();
    const first = await handOver(0);
    let tracked = trackFrame(deps, first.photo, first.harness, DEFAULT_OPTIONS, null);
    expect(tracked.hidden).toEqual([]);
    for (let k = 10; k <= 30; k += 4) {
      const previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      tracked = trackFrame(deps, (await handOver(k)).photo, first.harness, DEFAULT_OPTIONS, previous, tracked.connector);
    }
    expect(tracked.hidden.length).toBeGreaterThan(0);
    for (const c of tracked.output.result.cables) {
      expect(c.start_hidden === true, c.id).toBe(tracked.hidden.includes(c.id));
      if (c.start_hidden) expect(c.status, c.id).not.toBe('ok');
    }
  }, 120_000);

  it('reports few of the cables a hand lies across ok, and calls none clear of the hand occluded (occluder_check)', async () => {
    // Development seed 127: an arm across the middle of eight cables, the connector clear;
    // every frame followed, as the app does at full speed.
    const across = { from: [560, -60], to: [380, 250], width_px: 70, frames: [10, 45] };
    const deps = await loadEngine();
    const render = (k: number) => renderFrame(deps.core, { ...frameScene({ n_cables: 8, hand: across }, k, n), seed: 127 });
    const first = render(0);
    let tracked = trackFrame(deps, first.photo, first.harness, DEFAULT_OPTIONS, null);
    expect(tracked.bench).not.toBeNull();
    let [under, clear] = [0, 0];
    const okUnder: string[] = [];
    for (let k = 1; k <= 32; k++) {
      const previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      const { photo, truth } = render(k);
      tracked = trackFrame(deps, photo, first.harness, DEFAULT_OPTIONS, previous, tracked.connector, null, tracked.bench);
      const hand = handAt(across as VideoHand, k);
      if (!hand) {
        expect(tracked.occluded, `frame ${k}, before the hand`).toEqual([]);
        continue;
      }
      for (const c of tracked.output.result.cables) {
        const t = truth.cables.find((x) => x.id === c.id)!;
        // The length of the cable hidden deep under the arm (a diameter inside its edge, past
        // its shading), and how near the arm it comes, in diameters.
        const gaps = t.polyline.map((p) => capsuleGap(p, hand) / truth.D_px);
        const coveredD = (gaps.filter((g) => g < -1).length * lengthOf(t.polyline)) / t.polyline.length / truth.D_px;
        if (coveredD >= 2) {
          under++;
          if (c.status === 'ok') okUnder.push(`${k}:${c.id}`);
        }
        if (Math.min(...gaps) >= 3) {
          clear++;
          expect(c.occluded, `frame ${k}: ${c.id} clear of the hand`).toBeUndefined();
        }
        if (c.occluded) expect(c.status).not.toBe('ok');
      }
    }
    // Measured: 21 of the 101 ok (75 without the check). What stays ok lies deep inside the
    // row of cables, where no bare bench shows between them (README, live mode).
    expect(under).toBeGreaterThan(50);
    expect(okUnder.length, okUnder.join(' ')).toBeLessThan(under / 3);
    expect(clear).toBeGreaterThan(50);
  }, 180_000);

  it('sees no occluder on the bundled video, whose cables sway', async () => {
    const deps = await loadEngine();
    const first = await videoFrame(0);
    let tracked = trackFrame(deps, first.photo, first.spec, DEFAULT_OPTIONS, null);
    for (let k = 1; k <= 40; k++) {
      const previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      tracked = trackFrame(deps, (await videoFrame(k)).photo, first.spec, DEFAULT_OPTIONS, previous, tracked.connector, null, tracked.bench);
      expect(tracked.occluded, `frame ${k}`).toEqual([]);
    }
  }, 120_000);

  it('keeps the cables right on a frame of a slid harness, which the annotated corners get wrong', async () => {
    const deps = await loadEngine();
    const first = await slid(0);
    let previous = new Map<string, CableResult>();
    let tracked = trackFrame(deps, first.photo, first.harness, DEFAULT_OPTIONS, null);
    // Frame by frame to the one slid farthest along the connector (n / 4: 8 mm).
    for (let k = 1; k <= n / 4; k++) {
      previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      tracked = trackFrame(deps, (await slid(k)).photo, first.harness, DEFAULT_OPTIONS, previous, tracked.connector);
    }
    const { photo, harness, truth } = await slid(n / 4);
    const corner = (s: typeof tracked.spec) => (s as HarnessSpec).connector.first_corner;
    expect(Math.hypot(corner(tracked.spec)[0] - corner(harness)[0], corner(tracked.spec)[1] - corner(harness)[1])).toBeLessThan(0.1 * truth.D_px);
    // All cables but at most one right; with the corners where they were annotated, most wrong.
    expect(scoreResult(tracked.output.result, truth, truth.D_px).correct).toBeGreaterThanOrEqual(harness.cables.length - 1);
    const annotated = estimateSpec(deps, photo, first.harness, DEFAULT_OPTIONS);
    expect(scoreResult(annotated.result, truth, truth.D_px).correct).toBeLessThan(harness.cables.length / 2);
  }, 120_000);
});

describe('the rendered video (npm run synth:video)', () => {
  it('names each frame\'s scene in its truth, the one its frame was rendered from, so that --node follows the very frames the video holds', () => {
    const truth = readVideoTruth('public/samples/live-demo.truth.json');
    expect(truth.frames).toHaveLength(60);
    for (const k of [0, 17, 59]) {
      const named = truth.frames[k]!.scene;
      const rendered = { ...frameScene({}, k, 60), seed: 5 };
      for (const [key, value] of Object.entries(rendered)) expect(named[key], `frame ${k}: ${key}`).toEqual(value);
    }
  });

  it('blurs a frame along the sway by sway_blur_px at the fastest swing and not at all where the swing turns', () => {
    const n = 60;
    expect(frameScene({ sway_blur_px: 6 }, 0, n)).toMatchObject({ motion_blur_px: 6, motion_blur_deg: 90, n_cables: 6 });
    expect(frameScene({ sway_blur_px: 6 }, n / 4, n).motion_blur_px).toBeUndefined();
    expect(frameScene({ sway_blur_px: 6, n_cables: 8 }, n / 8, n)).toMatchObject({ motion_blur_px: expect.closeTo(6 * Math.SQRT1_2, 9), n_cables: 8 });
    expect(frameScene({ sway_blur_px: 6 }, 3, n)).not.toHaveProperty('sway_blur_px');
  });

  it('slides the connector by slide_mm and turns it by turn_deg over the video, from where frame 0 has it (the annotation) and back', () => {
    const n = 60;
    expect(frameScene({ slide_mm: 16 }, 0, n)).not.toHaveProperty('connector_shift_mm');
    expect(frameScene({ slide_mm: 16 }, n / 4, n).connector_shift_mm).toEqual([expect.closeTo(4, 9), expect.closeTo(8, 9)]);
    expect(frameScene({ slide_mm: 16 }, n / 2, n).connector_shift_mm).toEqual([expect.closeTo(8, 9), expect.closeTo(0, 9)]);
    expect(frameScene({ slide_mm: 16 }, 1, n)).not.toHaveProperty('slide_mm');
    // turn_deg: turned turn_deg / 2 either way about the connector's middle and back.
    expect(frameScene({ turn_deg: 20 }, 0, n)).not.toHaveProperty('connector_turn_deg');
    expect(frameScene({ turn_deg: 20 }, n / 4, n).connector_turn_deg).toBeCloseTo(10, 9);
    expect(frameScene({ turn_deg: 20 }, (3 * n) / 4, n).connector_turn_deg).toBeCloseTo(-10, 9);
    expect(frameScene({ turn_deg: 20 }, 1, n)).not.toHaveProperty('turn_deg');
    // motion_cycles: half a loop slides the connector out and ends the video there.
    expect(frameScene({ slide_mm: 16, motion_cycles: 0.5 }, n, n).connector_shift_mm).toEqual([expect.closeTo(8, 9), expect.closeTo(0, 9)]);
    expect(frameScene({ slide_mm: 16, motion_cycles: 0.5 }, n / 2, n)).toEqual(frameScene({ slide_mm: 16 }, n / 4, n));
    expect(frameScene({ motion_cycles: 2 }, n / 4, n)).toEqual(frameScene({}, n / 2, n));
  });

  it('picks the colours on a frame by the generator\'s own rule (bench:live --decoded picks them on the decoded frame, as an operator would)', async () => {
    for (const config of [{}, { n_cables: 8, background: 'blocks', sway_blur_px: 5 }]) {
      const { photo, harness, truth } = renderFrame((await loadEngine()).core, { ...frameScene(config, 0, 60), seed: 9 });
      const blank = { ...harness, cables: harness.cables.map((c) => ({ ...c, color_rgb: [0, 0, 0] as [number, number, number] })) };
      const picked = pickedOn(photo, truth, blank);
      // The truth's points are about D/2 apart, the generator's 0.5 mm: medians within a few levels.
      picked.cables.forEach((c, i) => c.color_rgb.forEach((v, k) => expect(Math.abs(v - harness.cables[i]!.color_rgb[k]!), `${c.id} channel ${k}`).toBeLessThanOrEqual(4)));
      // Each label gets one colour, as from a colour table.
      for (const c of picked.cables) expect(c.color_rgb).toEqual(picked.cables.find((o) => o.label === c.label)!.color_rgb);
    }
  });

  it('refuses a --config that is not an object of options, or a blur, slide, turn, number of loops or hand out of range, with the field named and exit 2, writing nothing', () => {
    const dir = mkdtempSync(join(tmpdir(), 'dlo-video-'));
    for (const [config, says] of [['[1]', '--config is not usable: it must be a JSON object'], ['{"sway_blur_px":"big"}', '--config sway_blur_px must be a number of pixels from 0 to 50'], ['{"slide_mm":-1}', '--config slide_mm must be a number of millimetres from 0 to 100'], ['{"turn_deg":91}', '--config turn_deg must be a number of degrees from 0 to 90'], ['{"motion_cycles":0}', '--config motion_cycles must be a number of loops over the video, above 0'], ['{"hand":{"from":[0,0],"to":[1,"x"],"width_px":9,"frames":[1,2]}}', '--config hand from and to must be two finite pixel coordinates'], ['{"hand":{"from":[0,0],"to":[1,1],"width_px":9,"frames":[30,10]}}', '--config hand frames must be two whole frame numbers, the first before the second'], ['{"hand":{"from":[0,0],"to":[1,1],"width_px":0,"frames":[1,2]}}', '--config hand width_px must be a number of pixels above 0'], ['{"hand":{"from":[0,0],"to":[1,1],"width_px":9,"frames":[1,2],"glove":1}}', '--config hand has no field "glove"'], ['{"hand":{"from":[0,0],"to":[1,1],"width_px":9,"frames":[1,2],"color_rgb":[0,0,300]}}', '--config hand color_rgb must be three numbers from 0 to 255'], ['{"hand":{"from":[0,0],"to":[1,1],"width_px":9,"frames":[1,2],"fingers":2.5}}', '--config hand fingers must be a whole number from 0 to 5, got 2.5'], ['{nope', '--config is not usable']] as const) {
      const r = spawnSync(join('node_modules', '.bin', 'tsx'), ['web/src/cli/synth-video.ts', '--out', dir, '--config', config], { encoding: 'utf8' });
      expect(r.status, config).toBe(2);
      expect(r.stderr).toContain(says);
    }
    expect(readdirSync(dir)).toEqual([]);
  }, 60_000);
});
