// Live mode driven in Chromium on the bundled video (issue 17), for the browser test and
// `bench:live`: the live demo is started, runs to the video's end, and its live log is
// scored frame by frame against the video's truth (public/samples/live-demo.truth.json).

import { readFileSync } from 'node:fs';
import { basename, dirname } from 'node:path';
import type { Page } from 'playwright-core';
import type { AnySpec, CableResult, HarnessSpec, ResultFile, TruthFile } from '../../web/src/contract/types.ts';
import type { CoreModule, Photo } from '../../web/src/engine/driver.ts';
import { scoreResult } from '../../web/src/contract/scoring.ts';
import { launchHeadless } from '../../web/src/cli/chromium.ts';
import { serveDirectory } from '../../web/src/cli/serve.ts';

export interface LiveLog {
  frames_per_second: number;
  frames: {
    media_time_s: number;
    at_ms: number;
    elapsed_ms: number;
    engine_ms: number;
    lost: string[];
    connector_shift_px: [number, number] | null;
    connector_found: boolean | null;
    cables: Pick<CableResult, 'id' | 'status' | 'polyline' | 'start_hidden' | 'occluded'>[];
  }[];
}

export interface LiveScore {
  frames: number;
  frames_per_second: number;
  median_frame_ms: number;
  /** Of it, the engine in the worker. */
  median_engine_ms: number;
  /** Strictly correct cables over all frames followed, and per frame. */
  accuracy: number;
  per_frame: { frame: number; correct: number; cables: number; ok_right: number; ok: number }[];
  /** Of the cables the live result called ok, the share strictly correct. */
  ok_right: number;
  lost_frames: number;
}

/** Starts the live demo on `page` (the built app, loaded) and returns its live log once the video has ended. */
export async function runLiveDemo(page: Page, timeout = 60_000): Promise<LiveLog> {
  await page.getByTestId('live-demo').click();
  return liveLogAtEnd(page, timeout);
}

/** Opens `spec` and plays `video` in live mode on `page`; the live log once the video has ended. */
export async function runLiveVideo(page: Page, video: string, spec: string, timeout = 60_000): Promise<LiveLog> {
  await page.getByTestId('spec-input').setInputFiles(spec);
  await page.getByTestId('video-input').setInputFiles(video);
  return liveLogAtEnd(page, timeout);
}

async function liveLogAtEnd(page: Page, timeout: number): Promise<LiveLog> {
  try {
    await page.waitForFunction(() => document.querySelector('[data-testid="live-status"]')?.textContent?.includes('frozen'), undefined, { timeout, polling: 200 });
  } catch (e) {
    throw new Error(`live mode did not stop at the video's end: "${await page.getByTestId('live-status').textContent()}", message "${await page.getByTestId('message').textContent()}" (${(e as Error).message})`);
  }
  const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId('live-log').click()]);
  return JSON.parse(readFileSync((await dl.path())!, 'utf8')) as LiveLog;
}

export interface VideoTruth {
  fps: number;
  frames: (TruthFile & { D_px: number; scene: Record<string, unknown> })[];
}

export const readVideoTruth = (file: string) => JSON.parse(readFileSync(file, 'utf8')) as VideoTruth;

/** A video frame rendered from its scene (a truth frame's `scene`, or `frameScene`'s) as the
 *  video was before encoding, with the spec and truth the generator describes it by (`free`
 *  in the scene: the free-cable generator's). */
export function renderFrame<S extends AnySpec = HarnessSpec>(core: CoreModule, scene: Record<string, unknown>): { photo: Photo; harness: S; truth: TruthFile & { D_px: number } } {
  type Rendered = { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void };
  const synth = core as unknown as { synthesize(json: string): Rendered; synthesize_free(json: string): Rendered };
  const { free, ...config } = scene;
  const rendered = free ? synth.synthesize_free(JSON.stringify(config)) : synth.synthesize(JSON.stringify(config));
  const { harness, truth } = JSON.parse(rendered.description_json()) as { harness: S; truth: TruthFile & { D_px: number } };
  const photo = { width: rendered.width, height: rendered.height, orientation: 1, rgb: rendered.rgb() };
  rendered.free();
  return { photo, harness, truth };
}

/** Frame `k`'s cables scored against its truth (`scoreResult`, strictly correct per cable). */
export function scoreFrame(cables: Pick<CableResult, 'id' | 'status' | 'polyline'>[], truth: VideoTruth, k: number, elapsedMs = 0) {
  const t = truth.frames[k]!;
  const result = { version: 1, image_size: t.image_size, mm_per_px: t.mm_per_px, cables, elapsed_ms: elapsedMs } as ResultFile;
  const s = scoreResult(result, t, t.D_px);
  const ok = s.cables.filter((c) => c.status === 'ok');
  return { frame: k, correct: s.correct, cables: s.scored, ok: ok.length, ok_right: ok.filter((c) => c.correct).length, wrong: s.cables.filter((c) => !c.correct).map((c) => c.id) };
}

export function scoreLive(log: LiveLog, truthFile = 'public/samples/live-demo.truth.json'): LiveScore {
  const truth = readVideoTruth(truthFile);
  const perFrame = log.frames.map((f) => scoreFrame(f.cables, truth, Math.min(truth.frames.length - 1, Math.round(f.media_time_s * truth.fps)), f.elapsed_ms));
  const sum = (k: 'correct' | 'cables' | 'ok' | 'ok_right') => perFrame.reduce((a, f) => a + f[k], 0);
  const ms = log.frames.map((f) => f.elapsed_ms).sort((a, b) => a - b);
  const engine = log.frames.map((f) => f.engine_ms).sort((a, b) => a - b);
  return {
    frames: log.frames.length,
    frames_per_second: log.frames_per_second,
    median_frame_ms: ms[Math.floor(ms.length / 2)] ?? NaN,
    median_engine_ms: engine[Math.floor(engine.length / 2)] ?? NaN,
    accuracy: sum('correct') / Math.max(1, sum('cables')),
    per_frame: perFrame,
    ok_right: sum('ok_right') / Math.max(1, sum('ok')),
    lost_frames: log.frames.filter((f) => f.lost.length > 0).length,
  };
}

/** Every frame of `video` (a WebM from `synth:video`) as Chromium decodes it, in order:
 *  played slowly, each frame copied in its frame callback, and played again, slower, for the
 *  frames a loaded machine let pass (the decoder gives the same pixels every time); it stops
 *  once the first `count` frames are there. A frame still missing after that is an error,
 *  not a gap. */
export async function decodeVideoFrames(video: string, fps: number, count: number): Promise<Photo[]> {
  const server = await serveDirectory(dirname(video));
  const browser = await launchHeadless(['--autoplay-policy=no-user-gesture-required']);
  try {
    const page = await browser.newPage();
    await page.goto(server.url);
    let got: number[] = [];
    for (const rate of [0.25, 0.1, 0.04]) {
      // As text: the TypeScript toolchain's helpers do not exist in the page.
      got = (await page.evaluate(`(async (src, fps, rate, count) => {
        const v = document.createElement('video');
        v.src = src; v.muted = true; v.playbackRate = rate;
        window.decoded ??= {};
        let ctx = null;
        await new Promise((resolve, reject) => {
          const cb = (_now, meta) => {
            const k = Math.round(meta.mediaTime * fps);
            if (!(k in window.decoded)) {
              ctx ??= new OffscreenCanvas(v.videoWidth, v.videoHeight).getContext('2d', { willReadFrequently: true });
              ctx.drawImage(v, 0, 0);
              const rgba = ctx.getImageData(0, 0, v.videoWidth, v.videoHeight).data;
              let s = '';
              for (let i = 0; i < rgba.length; i += 4) s += String.fromCharCode(rgba[i], rgba[i + 1], rgba[i + 2]);
              window.decoded[k] = [v.videoWidth, v.videoHeight, btoa(s)];
            }
            // The first \`count\` frames are all there: the rest of the video is not needed.
            if (Array.from({ length: count }, (_, j) => j in window.decoded).every(Boolean)) return v.pause(), resolve();
            v.requestVideoFrameCallback(cb);
          };
          v.requestVideoFrameCallback(cb);
          v.onended = () => resolve();
          v.onerror = () => reject(new Error('the video could not be played'));
          v.play().catch(reject);
        });
        return Object.keys(window.decoded).map(Number);
      })(${JSON.stringify(`${server.url.replace(/\/$/, '')}/${basename(video)}`)}, ${fps}, ${rate}, ${count})`)) as number[];
      if (Array.from({ length: count }, (_, k) => k).every((k) => got.includes(k))) break;
    }
    const frames: Photo[] = [];
    for (let k = 0; k < count; k++) {
      if (!got.includes(k)) throw new Error(`${video}: frame ${k} was not presented while decoding (got ${got.length} of ${count})`);
      const [width, height, b64] = (await page.evaluate(`window.decoded[${k}]`)) as [number, number, string];
      frames.push({ width, height, orientation: 1, rgb: new Uint8Array(Buffer.from(b64, 'base64')) });
    }
    return frames;
  } finally {
    await browser.close();
    await server.close();
  }
}

/** The generator's operator picks (`synthetic.rs`, "Reference colours"), on the true
 *  centrelines of frame `truthFrame`. The same rule on any frame: each label's colour is the
 *  per-channel median of the pixels under its cables' true centrelines from 6 mm to 106 mm
 *  along them (the truth's points, about D/2 apart). */
export const PICK_FROM_MM = 6;
export const PICK_UNTIL_MM = 106;

/** `spec` with its colours picked as an operator would on `photo` (`--decoded`: the frame as
 *  decoded, which is what an operator clicking in the app sees). */
export function pickedOn<S extends AnySpec>(photo: Photo, truthFrame: TruthFile, spec: S): S {
  if (!truthFrame.mm_per_px) throw new Error("pickedOn: the truth frame has no mm_per_px, so 6 mm along a cable is unknown");
  const pxPerMm = 1 / truthFrame.mm_per_px;
  const samples = new Map<string, number[][]>();
  for (const c of truthFrame.cables) {
    const label = spec.cables.find((s) => s.id === c.id)?.label ?? c.id;
    let arc = 0;
    for (let i = 1; i < c.polyline.length; i++) {
      const [a, b] = [c.polyline[i - 1]!, c.polyline[i]!];
      arc += Math.hypot(b[0] - a[0], b[1] - a[1]);
      if (arc < PICK_FROM_MM * pxPerMm) continue;
      if (arc > PICK_UNTIL_MM * pxPerMm) break;
      const [x, y] = [Math.round(b[0]), Math.round(b[1])];
      if (x < 0 || y < 0 || x >= photo.width || y >= photo.height) continue;
      const k = 3 * (y * photo.width + x);
      const list = samples.get(label) ?? [];
      list.push([photo.rgb[k]!, photo.rgb[k + 1]!, photo.rgb[k + 2]!]);
      samples.set(label, list);
    }
  }
  const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;
  const cables = (spec.cables as AnySpec['cables']).map((c) => {
    const s = samples.get(c.label ?? c.id);
    return s?.length ? { ...c, color_rgb: [0, 1, 2].map((k) => median(s.map((p) => p[k]!))) as [number, number, number] } : c;
  });
  return { ...spec, cables };
}
