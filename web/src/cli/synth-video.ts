// A short synthetic video of a harness being moved (issue 17), with exact truth per frame,
// for live mode's demo, its browser test and `bench:live`:
//   npm run synth:video -- [--out public/samples --name live-demo --frames 60 --fps 30 --seed 5]
//                          [--config '{"n_cables":8,"background":"blocks","sway_blur_px":6,"slide_mm":12,"turn_deg":20,"motion_cycles":0.5}']
//                          [--config '{"free":true,"n_cables":5,"motion_px":24,"motion_deg":20,"loops":1}']
//                          [--config '{"hand":{"from":[330,-60],"to":[300,220],"width_px":70,"frames":[20,44]}}']
// The connector stays put (clamped to the bench, as in a test rig; `slide_mm` slides it,
// `turn_deg` turns it) while the cables sway:
// frame k is the harness generator's scene at a bend that swings smoothly with k, so every
// frame has its own truth. The frames are encoded as VP8 WebM by Chromium's WebCodecs
// (the Debian chromium the browser tests use) and webm-muxer. Writes NAME.webm,
// NAME.harness.json (frame 0's annotation, valid for every frame unless the connector
// slides) and NAME.truth.json
// (`{ version, fps, frames: [truth per frame] }`).
// With `"free": true` the video shows loose cables (the free-cable generator, no connector)
// moved on the bench: each cable slides and turns on its own (`motion_px`, `motion_deg`),
// and the annotation is frame 0's start points, which live mode then has to follow.

import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { launchHeadless } from './chromium.ts';
import { loadCore } from '../engine/node.ts';
import { reportWritten, runWhenScript } from './files.ts';
import { serveDirectory } from './serve.ts';

interface SynthCore {
  synthesize(json: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void };
  synthesize_free(json: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void };
  encode_png(w: number, h: number, rgb: Uint8Array): Uint8Array;
}

/** The scene of the video: a 6-cable harness in a 640×400 frame, cables about 6 px wide. */
export const VIDEO_SCENE = { width: 640, height: 400, n_cables: 6, px_per_mm: 3, cable_diameter_mm: 2, gap_mm: 1.5, noise_sigma: 2, blur_sigma: 0.6 };

/** The scene of a free-cable video (`"free": true`): four loose cables about 6 px wide in a
 *  640×400 frame, each sliding by up to 24 px and turning through up to 20° over the video
 *  (the free-cable generator's `motion_px`, `motion_deg`). */
export const FREE_VIDEO_SCENE = { width: 640, height: 400, n_cables: 4, diameter_px: 6, length_share: [0.5, 1.0], mm_per_px: 1 / 3, noise_sigma: 2, blur_sigma: 0.6, motion_px: 24, motion_deg: 20 };

/** The bend of frame `k` of `n`: one full swing from gentle to strong and back. */
export const bendOf = (k: number, n: number) => 0.55 + 0.45 * Math.sin((2 * Math.PI * k) / n);

/** How fast the swing is at frame `k` of `n`, 0 (turning) to 1 (fastest): `bendOf`'s slope. */
export const swingSpeedOf = (k: number, n: number) => Math.abs(Math.cos((2 * Math.PI * k) / n));

/** The generator's scene of frame `k` of `n`: `config` (the harness generator's options
 *  over `VIDEO_SCENE`) at that frame's bend. `sway_blur_px` (the video's own option, not
 *  the generator's) blurs each frame along the cables' sway, across the run, by that many
 *  pixels at the fastest swing, as a camera's exposure blurs a cable moved by hand. */
/** `hand` (the video's own option): an operator's arm reaching in over the bench and out
 *  again, from `from` (px, off the photo) towards `to` (the fingertips at full reach, or
 *  where the fingers start), `width_px` wide, between frames `frames[0]` and `frames[1]` (in
 *  neither of them); `color_rgb`, another skin tone or a glove (the generator's default: a
 *  light skin tone); `fingers`, how many reach on past `to` (0–5, the generator's `Hand`). */
export interface VideoHand {
  from: [number, number];
  to: [number, number];
  width_px: number;
  frames: [number, number];
  color_rgb?: [number, number, number];
  fingers?: number;
}

/** The generator's `hand` in frame `k`, or none: the fingertips go from `from` to `to` and
 *  back over the hand's frames, as a sine. */
export function handAt(hand: VideoHand | undefined, k: number): Omit<VideoHand, 'frames'> | undefined {
  if (!hand || k <= hand.frames[0] || k >= hand.frames[1]) return undefined;
  const reach = Math.sin((Math.PI * (k - hand.frames[0])) / (hand.frames[1] - hand.frames[0]));
  const tip: [number, number] = [hand.from[0] + reach * (hand.to[0] - hand.from[0]), hand.from[1] + reach * (hand.to[1] - hand.from[1])];
  return { from: hand.from, to: tip, width_px: hand.width_px, ...(hand.color_rgb ? { color_rgb: hand.color_rgb } : {}), ...(hand.fingers ? { fingers: hand.fingers } : {}) };
}

/** Why `hand` cannot be a video's `hand` option, or null when it can. */
export function handProblem(hand: unknown, frames: number): string | null {
  const h = hand as Partial<VideoHand> | null;
  const point = (p: unknown) => Array.isArray(p) && p.length === 2 && p.every((v) => typeof v === 'number' && Number.isFinite(v) && Math.abs(v) <= 100_000);
  if (typeof h !== 'object' || h === null || Array.isArray(h)) return 'must be an object { from, to, width_px, frames[, color_rgb][, fingers] }';
  for (const key of Object.keys(h)) if (!['from', 'to', 'width_px', 'frames', 'color_rgb', 'fingers'].includes(key)) return `has no field ${JSON.stringify(key).slice(0, 40)} (it takes from, to, width_px, frames, color_rgb, fingers)`;
  if (!point(h.from) || !point(h.to)) return 'from and to must be two finite pixel coordinates each';
  if (typeof h.width_px !== 'number' || !(h.width_px > 0 && h.width_px <= 2000)) return `width_px must be a number of pixels above 0 and at most 2000, got ${JSON.stringify(h.width_px)}`;
  const f = h.frames;
  if (!Array.isArray(f) || f.length !== 2 || !f.every((v) => Number.isInteger(v)) || !(f[0]! >= 0 && f[0]! < f[1]! && f[1]! <= frames))
    return `frames must be two whole frame numbers, the first before the second, within the video's ${frames}`;
  const c = h.color_rgb;
  if (c !== undefined && !(Array.isArray(c) && c.length === 3 && c.every((v) => typeof v === 'number' && v >= 0 && v <= 255)))
    return 'color_rgb must be three numbers from 0 to 255';
  if (h.fingers !== undefined && !(Number.isInteger(h.fingers) && h.fingers >= 0 && h.fingers <= 5)) return `fingers must be a whole number from 0 to 5, got ${JSON.stringify(h.fingers).slice(0, 40)}`;
  return null;
}

export function frameScene(config: Record<string, unknown>, k: number, frames: number): Record<string, unknown> {
  const { hand: videoHand, ...rest } = config;
  const hand = handAt(videoHand as VideoHand | undefined, k);
  const withHand = (scene: Record<string, unknown>) => (hand ? { ...scene, hand } : scene);
  config = rest;
  if (config.free === true) {
    // `free` marks the free-cable generator's scene (`renderFrame`, `writeVideo`).
    const { motion_cycles: cycles = 1, ...scene } = { ...FREE_VIDEO_SCENE, ...config };
    return withHand({ ...scene, free: true, motion_phase: k / (frames / Number(cycles)) });
  }
  const { sway_blur_px: swayBlur = 0, slide_mm: slide = 0, turn_deg: turn = 0, motion_cycles: cycles = 1, ...scene } = { ...VIDEO_SCENE, ...config };
  // `motion_cycles` (the video's own option): how many loops of the whole motion (sway,
  // slide, turn) the video holds; 0.5 moves the harness one way and ends there, as an
  // operator who slides it and stops.
  const n = frames / Number(cycles);
  const blur = Number(swayBlur) * swingSpeedOf(k, n);
  const shift = connectorShiftOf(Number(slide), k, n);
  // `turn_deg` (the video's own option): the harness turned on the bench, `turn_deg` / 2
  // either way about the connector's middle and back, in one loop over the video.
  const turned = (Number(turn) / 2) * Math.sin((2 * Math.PI * k) / n);
  // Under a twentieth of a pixel (where the swing turns) is no blur.
  return withHand({
    ...scene,
    bend: bendOf(k, n),
    ...(blur >= 0.05 ? { motion_blur_px: blur, motion_blur_deg: 90 } : {}),
    ...(shift[0] !== 0 || shift[1] !== 0 ? { connector_shift_mm: shift } : {}),
    ...(turned !== 0 ? { connector_turn_deg: turned } : {}),
  });
}

/** `slide_mm` (the video's own option): the harness, connector and all, slides over the
 *  bench in one loop over the video, from where it was annotated in frame 0 and back:
 *  `slide_mm` / 2 either way along the connector and up to `slide_mm` / 2 into the picture
 *  (the generator's `connector_shift_mm`: along the exit direction, along the connector). */
export function connectorShiftOf(slideMm: number, k: number, n: number): [number, number] {
  const a = (2 * Math.PI * k) / n;
  return [(slideMm / 4) * (1 - Math.cos(a)), (slideMm / 2) * Math.sin(a)];
}

/** The truth's centrelines with points about D/2 apart, to 0.01 px (the generator samples
 *  them every 0.1 mm, which for 45 frames makes megabytes to no purpose). */
function thinTruth(truth: Record<string, unknown>): Record<string, unknown> {
  const d = truth.D_px as number;
  const cables = (truth.cables as { polyline: [number, number][] }[]).map((c) => {
    const kept: [number, number][] = [];
    for (const p of c.polyline) {
      const last = kept[kept.length - 1];
      if (!last || Math.hypot(p[0] - last[0], p[1] - last[1]) >= d / 2) kept.push(p);
    }
    const end = c.polyline[c.polyline.length - 1];
    if (end && kept[kept.length - 1] !== end) kept.push(end);
    return { ...c, polyline: kept.map(([x, y]) => [Math.round(x * 100) / 100, Math.round(y * 100) / 100]) };
  });
  return { ...truth, cables };
}

export interface VideoFiles {
  video: string;
  harness: string;
  truth: string;
}

export async function writeVideo(dir: string, name: string, opts: { frames: number; fps: number; seed: number; config?: Record<string, unknown> }): Promise<VideoFiles> {
  const core = (await loadCore()) as unknown as SynthCore;
  const pngs: Uint8Array[] = [];
  const truths: unknown[] = [];
  let harness: Record<string, unknown> | undefined;
  let size: [number, number] = [0, 0];
  for (let k = 0; k < opts.frames; k++) {
    const { free, ...config }: Record<string, unknown> = { ...frameScene(opts.config ?? {}, k, opts.frames), seed: opts.seed };
    const scene = free ? core.synthesize_free(JSON.stringify(config)) : core.synthesize(JSON.stringify(config));
    const desc = JSON.parse(scene.description_json()) as { harness: Record<string, unknown>; truth: Record<string, unknown> };
    // A free scene's truth names its generator, so that the frame can be rendered again.
    if (free) desc.truth.scene = { ...(desc.truth.scene as Record<string, unknown>), free: true };
    pngs.push(core.encode_png(scene.width, scene.height, scene.rgb()));
    size = [scene.width, scene.height];
    scene.free();
    // Frame 0's annotation: the bend does not change it; with `slide_mm` the connector moves
    // from there (live mode follows it).
    harness ??= { ...desc.harness, image: `${name}.webm` };
    truths.push({ ...thinTruth(desc.truth), image: `${name}.webm#frame=${k}` });
  }
  const bytes = await encodeWebm(pngs, size, opts.fps);
  mkdirSync(dir, { recursive: true });
  const files = { video: join(dir, `${name}.webm`), harness: join(dir, `${name}.harness.json`), truth: join(dir, `${name}.truth.json`) };
  writeFileSync(files.video, bytes);
  writeFileSync(files.harness, JSON.stringify(harness, null, 1) + '\n');
  writeFileSync(files.truth, JSON.stringify({ version: 1, fps: opts.fps, frames: truths }) + '\n');
  return files;
}

/** Runs in the page (as text: the TypeScript toolchain's helpers do not exist there):
 *  encodes the `count` PNG frames the site serves as `frames/K.png` with WebCodecs' VP8 and
 *  webm-muxer, frame k at k / fps seconds, a key frame every second, at 2 Mbit/s for
 *  640×400 and as many bits per pixel at other sizes; returns the WebM as base64. The
 *  frames are fetched one by one: handed over in one string, 60 frames of 1280×800 (about
 *  200 MB of base64) closed the page. */
const ENCODE_IN_PAGE = `async (width, height, fps, count) => {
  const { Muxer, ArrayBufferTarget } = window.WebMMuxer;
  const muxer = new Muxer({ target: new ArrayBufferTarget(), video: { codec: 'V_VP8', width, height, frameRate: fps } });
  let failure = null;
  const encoder = new VideoEncoder({ output: (chunk, meta) => muxer.addVideoChunk(chunk, meta), error: (e) => { failure = e; } });
  encoder.configure({ codec: 'vp8', width, height, bitrate: Math.round((2000000 * width * height) / (640 * 400)), framerate: fps });
  for (let k = 0; k < count; k++) {
    const blob = await (await fetch('frames/' + k + '.png')).blob();
    const frame = new VideoFrame(await createImageBitmap(blob), { timestamp: Math.round((k * 1e6) / fps), duration: Math.round(1e6 / fps) });
    encoder.encode(frame, { keyFrame: k % fps === 0 });
    frame.close();
  }
  await encoder.flush();
  if (failure) throw failure;
  muxer.finalize();
  const out = new Uint8Array(muxer.target.buffer);
  let s = '';
  for (let i = 0; i < out.length; i += 0x8000) s += String.fromCharCode(...out.subarray(i, i + 0x8000));
  return btoa(s);
}`;

/** Encodes PNG frames as VP8 WebM in Chromium, frame k at k / fps seconds. */
async function encodeWebm(pngs: Uint8Array[], [width, height]: [number, number], fps: number): Promise<Uint8Array> {
  const site = mkdtempSync(join(tmpdir(), 'dlo-encode-'));
  writeFileSync(join(site, 'index.html'), '<!doctype html><title>encode</title>');
  mkdirSync(join(site, 'frames'));
  pngs.forEach((png, k) => writeFileSync(join(site, 'frames', `${k}.png`), png));
  // The package's CommonJS entry is its browser build too (it defines `WebMMuxer`).
  writeFileSync(join(site, 'webm-muxer.js'), readFileSync(createRequire(import.meta.url).resolve('webm-muxer')));
  const server = await serveDirectory(site);
  const browser = await launchHeadless();
  try {
    const page = await browser.newPage();
    await page.goto(server.url); // a secure context (127.0.0.1): WebCodecs needs one
    await page.addScriptTag({ url: 'webm-muxer.js' });
    const base64 = (await page.evaluate(`(${ENCODE_IN_PAGE})(${width}, ${height}, ${fps}, ${pngs.length})`)) as string;
    return new Uint8Array(Buffer.from(base64, 'base64'));
  } finally {
    await browser.close();
    await server.close();
    rmSync(site, { recursive: true, force: true });
  }
}

async function main(argv: string[]): Promise<number> {
  const { values } = parseArgs({
    args: argv,
    options: { out: { type: 'string' }, name: { type: 'string' }, frames: { type: 'string' }, fps: { type: 'string' }, seed: { type: 'string' }, config: { type: 'string' } },
  });
  const [frames, fps, seed] = [Number(values.frames ?? 60), Number(values.fps ?? 30), Number(values.seed ?? 5)];
  for (const [field, v, lo, hi] of [['frames', frames, 2, 600], ['fps', fps, 1, 60], ['seed', seed, 0, 2 ** 32]] as const)
    if (!Number.isInteger(v) || v < lo || v > hi) {
      console.error(`error: --${field} must be a whole number from ${lo} to ${hi}, got ${String(values[field])}`);
      return 2;
    }
  let config: Record<string, unknown> = {};
  try {
    const parsed: unknown = values.config ? JSON.parse(values.config) : {};
    if (typeof parsed !== 'object' || parsed === null || Array.isArray(parsed)) throw new Error('it must be a JSON object of the generator\'s options');
    config = parsed as Record<string, unknown>;
  } catch (e) {
    console.error(`error: --config is not usable: ${(e as Error).message}`);
    return 2;
  }
  if (config.free !== undefined && config.free !== true && config.free !== false) {
    console.error(`error: --config free must be true or false, got ${JSON.stringify(config.free)}`);
    return 2;
  }
  if (config.free === true)
    for (const key of ['sway_blur_px', 'slide_mm', 'turn_deg'])
      if (key in config) {
        console.error(`error: --config ${key} moves a harness's connector or sways its cables; a free-cable video ("free": true) moves its cables with motion_px and motion_deg`);
        return 2;
      }
  const swayBlur = config.sway_blur_px ?? 0;
  if (typeof swayBlur !== 'number' || !(swayBlur >= 0 && swayBlur <= 50)) {
    console.error(`error: --config sway_blur_px must be a number of pixels from 0 to 50, got ${JSON.stringify(swayBlur)}`);
    return 2;
  }
  const slide = config.slide_mm ?? 0;
  if (typeof slide !== 'number' || !(slide >= 0 && slide <= 100)) {
    console.error(`error: --config slide_mm must be a number of millimetres from 0 to 100, got ${JSON.stringify(slide)}`);
    return 2;
  }
  const cycles = config.motion_cycles ?? 1;
  if (typeof cycles !== 'number' || !(cycles > 0 && cycles <= 10)) {
    console.error(`error: --config motion_cycles must be a number of loops over the video, above 0 and at most 10, got ${JSON.stringify(cycles)}`);
    return 2;
  }
  const turn = config.turn_deg ?? 0;
  if (typeof turn !== 'number' || !(turn >= 0 && turn <= 90)) {
    console.error(`error: --config turn_deg must be a number of degrees from 0 to 90, got ${JSON.stringify(turn)}`);
    return 2;
  }
  const handIssue = config.hand === undefined ? null : handProblem(config.hand, frames);
  if (handIssue) {
    console.error(`error: --config hand ${handIssue}`);
    return 2;
  }
  return reportWritten(async () => {
    const f = await writeVideo(values.out ?? 'public/samples', values.name ?? 'live-demo', { frames, fps, seed, config });
    return [f.video, f.harness, f.truth];
  });
}

runWhenScript(import.meta.url, main);
