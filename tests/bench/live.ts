// Live mode's speed and accuracy (issue 17; a benchmark, not a test): the built app in
// headless Chromium plays the bundled video of a harness being moved
// (public/samples/live-demo.webm, `npm run synth:video`), follows it to the end, and the
// live log is scored frame by frame against the video's truth. Repeated runs, medians.
// `--video DIR/NAME` plays another video from `npm run synth:video -- --out DIR --name NAME`
// (its .webm, .harness.json and .truth.json); `--paper` runs the paper's method.
// `--node` follows every frame of the video as rendered before encoding (each frame's truth
// names its scene), in Node, one after another: the accuracy without the browser's timing
// (which frames get taken) and without the codec, the same in every run. `--independent`
// estimates every frame on its own with the full critique instead (no priors, the connector
// where it was annotated), for comparison; `--fixed-connector` does not follow the connector, `--fixed-starts` not free cables' starts;
// `--decoded` takes the frames as Chromium decodes the video instead (every frame, in order):
// the codec's losses alone, without the browser's timing. Its colours are picked on the
// first frame as decoded, as an operator clicking in the app would (`--spec-colours`: the
// spec file's, picked before encoding); so are the app's, played in Chromium.
// A video with a hand over the bench (`synth:video`'s `hand`) also gets the frames the hand
// is in scored apart from the others.
// `--node --against DIR` times this code's tracking against DIR's (another checkout, built)
// frame by frame instead (`timedAgainst`).
//   npm run bench:live [-- --runs N --px-per-d P --video DIR/NAME --paper --node [--decoded [--spec-colours] --verbose --without a,b --independent --fixed-connector --fixed-starts --save FILE | --against DIR] --out bench-out/live.json]

import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { launchHeadless } from '../../web/src/cli/chromium.ts';
import { build } from 'vite';
import { serveDirectory } from '../../web/src/cli/serve.ts';
import { decodeVideoFrames, pickedOn, readVideoTruth, renderFrame, runLiveDemo, runLiveVideo, scoreFrame, scoreLive, type LiveScore } from '../helpers/live.ts';
import { BEST_PIPELINE, PAPER_PIPELINE, estimateSpec } from '../../web/src/engine/driver.ts';
import { trackFrame, type TrackedFrame } from '../../web/src/engine/live.ts';
import type { BenchLook } from '../../web/src/engine/occluders.ts';
import type { ConnectorTrack } from '../../web/src/engine/connector-track.ts';
import type { FreeStarts } from '../../web/src/engine/start-track.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { validateSpec } from '../../web/src/contract/validate.ts';
import type { CableResult } from '../../web/src/contract/types.ts';

const { values } = parseArgs({ options: { runs: { type: 'string' }, 'px-per-d': { type: 'string' }, video: { type: 'string' }, paper: { type: 'boolean' }, node: { type: 'boolean' }, verbose: { type: 'boolean' }, without: { type: 'string' }, independent: { type: 'boolean' }, decoded: { type: 'boolean' }, 'spec-colours': { type: 'boolean' }, 'fixed-connector': { type: 'boolean' }, 'fixed-starts': { type: 'boolean' }, against: { type: 'string' }, save: { type: 'string' }, out: { type: 'string' } } });
const runs = Number(values.runs ?? 3);
const root = join(import.meta.dirname, '..', '..');
if (values.node) {
  const video = values.video ? resolve(values.video) : join(root, 'public', 'samples', 'live-demo');
  await (values.against ? timedAgainst(video, resolve(values.against)) : followInNode(video));
  process.exit(0);
}

/** `--node --against DIR`: this code's `trackFrame` and DIR's (a checkout of other code, its
 *  WASM built), frame by frame on the same frames before encoding, which one goes first
 *  alternating; `--runs` passes over the video. The medians of each one's time per frame,
 *  with the hand in the picture and without, and in how many frames the two gave the same
 *  cables (status and curve). */
async function timedAgainst(video: string, dir: string): Promise<void> {
  const other = {
    live: (await import(join(dir, 'web/src/engine/live.ts'))) as typeof import('../../web/src/engine/live.ts'),
    deps: await ((await import(join(dir, 'web/src/engine/node.ts'))) as typeof import('../../web/src/engine/node.ts')).loadEngine(),
  };
  const mine = { live: { trackFrame }, deps: await loadEngine() };
  const truth = readVideoTruth(`${video}.truth.json`);
  const spec = validateSpec(JSON.parse(readFileSync(`${video}.harness.json`, 'utf8')));
  const frames = truth.frames.map((f) => renderFrame(mine.deps.core, f.scene).photo);
  const handIn = (k: number) => (truth.frames[k]!.scene as { hand?: unknown }).hand !== undefined;
  const options = { algorithm: 'bwp' as const, critique: true, pxPerD: Number(values['px-per-d'] ?? 4), pipeline: values.paper ? PAPER_PIPELINE : BEST_PIPELINE };
  type Side = typeof mine;
  const ms = new Map<Side, { hand: number[]; without: number[] }>([[mine, { hand: [], without: [] }], [other as Side, { hand: [], without: [] }]]);
  let same = 0;
  for (let run = 0; run < runs; run++) {
    const state = new Map<Side, { previous: Map<string, CableResult> | null; connector: ConnectorTrack | null; starts: FreeStarts | null; bench: BenchLook | null }>();
    for (const side of ms.keys()) state.set(side, { previous: null, connector: null, starts: null, bench: null });
    for (let k = 0; k < frames.length; k++) {
      const cables: string[] = [];
      for (const side of (k + run) % 2 ? [mine, other as Side] : [other as Side, mine]) {
        const s = state.get(side)!;
        const t = performance.now();
        const tracked = side.live.trackFrame(side.deps, frames[k]!, spec, options, s.previous, s.connector, s.starts, s.bench);
        const dt = performance.now() - t;
        // The first frame is the annotated one (it takes the bench, starts the connector).
        if (k > 0) ms.get(side)![handIn(k) ? 'hand' : 'without'].push(dt);
        state.set(side, { previous: new Map(tracked.output.result.cables.map((c) => [c.id, c])), connector: tracked.connector, starts: tracked.starts, bench: tracked.bench });
        cables.push(JSON.stringify(tracked.output.result.cables.map(({ id, status, polyline }) => [id, status, polyline])));
      }
      if (run === 0 && cables[0] === cables[1]) same++;
    }
  }
  const median = (v: number[]) => (v.length ? [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]! : NaN);
  const [a, b] = [ms.get(mine)!, ms.get(other as Side)!];
  console.log(`${video} in Node, ${runs} passes, this code against ${dir}, ms per frame (medians):`);
  for (const part of ['hand', 'without'] as const)
    if (a[part].length) console.log(`  ${part === 'hand' ? 'with the hand in the picture' : 'without a hand'} (${a[part].length / runs} frames): ${median(a[part]).toFixed(1)} against ${median(b[part]).toFixed(1)} (×${(median(b[part]) / median(a[part])).toFixed(2)})`);
  console.log(`  the same cables (status and curve) in ${same} of ${frames.length} frames`);
}

/** `--node`: every frame re-rendered from its truth's scene (`--decoded`: decoded from the
 *  video) and followed in order. */
async function followInNode(video: string): Promise<void> {
  const deps = await loadEngine();
  const truth = readVideoTruth(`${video}.truth.json`);
  const annotated = validateSpec(JSON.parse(readFileSync(`${video}.harness.json`, 'utf8')));
  const options = { algorithm: 'bwp' as const, critique: true, pxPerD: Number(values['px-per-d'] ?? 4), pipeline: values.paper ? PAPER_PIPELINE : BEST_PIPELINE, without: values.without?.split(',') ?? [] };
  let previous: Map<string, CableResult> | null = null;
  const perFrame: ReturnType<typeof scoreFrame>[] = [];
  const ms: number[] = [];
  const saved: unknown[] = [];
  let lostFrames = 0;
  let connector: ConnectorTrack | null = null;
  let starts: FreeStarts | null = null;
  let bench: BenchLook | null = null;
  let startsMissed = 0;
  let connectorMissed = 0;
  let hiddenStarts = 0;
  let occluded = 0;
  const decoded = values.decoded ? await decodeVideoFrames(`${video}.webm`, truth.fps, truth.frames.length) : null;
  // The colours as an operator would pick them on the frame shown (`--decoded`: the first
  // frame as decoded; the spec file's were picked before encoding); `--spec-colours` keeps
  // the file's.
  const spec = decoded && !values['spec-colours'] ? pickedOn(decoded[0]!, truth.frames[0]!, annotated) : annotated;
  for (let k = 0; k < truth.frames.length; k++) {
    const frame = decoded ? decoded[k]! : renderFrame(deps.core, truth.frames[k]!.scene).photo;
    const t = performance.now();
    const tracked: TrackedFrame = values.independent
      ? { output: estimateSpec(deps, frame, spec, options), lost: [], hidden: [], occluded: [], bench: null, connector: null, starts: null, spec }
      : trackFrame(deps, frame, spec, options, previous, values['fixed-connector'] ? null : connector, values['fixed-starts'] ? null : starts, bench);
    ms.push(performance.now() - t);
    previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
    connector = tracked.connector;
    starts = tracked.starts;
    bench = tracked.bench;
    if (starts) startsMissed += Object.values(starts).filter((s) => !s.found).length;
    if (connector && !connector.found) connectorMissed++;
    if (tracked.lost.length) lostFrames++;
    hiddenStarts += tracked.hidden.length;
    occluded += tracked.occluded.length;
    const score = scoreFrame(tracked.output.result.cables, truth, k);
    if (values.save) saved.push({ lost: tracked.lost, cables: tracked.output.result.cables.map(({ id, status, polyline, confidence }) => ({ id, status, polyline, confidence })) });
    perFrame.push(score);
    if (values.verbose) console.log(`  frame ${k}: estimated again ${tracked.lost.join(' ') || '-'}; wrong ${score.wrong.join(' ') || '-'}${tracked.hidden.length ? `; start hidden ${tracked.hidden.join(' ')}` : ''}${tracked.occluded.length ? `; occluded ${tracked.occluded.join(' ')}` : ''}`);
  }
  const sum = (key: 'correct' | 'cables' | 'ok' | 'ok_right') => perFrame.reduce((a, f) => a + f[key], 0);
  console.log(`${video} in Node, ${perFrame.length} frames ${decoded ? `as decoded by Chromium (colours ${spec === annotated ? "the spec file's" : 'picked on the decoded first frame'})` : 'before encoding'}${values.paper ? ', --paper' : ''}${values.without ? `, without ${values.without}` : ''}${values.independent ? ', each frame on its own with the critique' : ''}: ${sum('correct')} of ${sum('cables')} cables strictly correct (${((100 * sum('correct')) / sum('cables')).toFixed(1)} %), ok right ${sum('ok_right')} of ${sum('ok')}, ${lostFrames} frames with a cable estimated again, ${starts ? `${startsMissed} cable-frames with the start not found` : `${connectorMissed} with the connector not found`}, ${hiddenStarts} cable-frames with the start hidden, ${occluded} occluded, median ${[...ms].sort((a, b) => a - b)[Math.floor(ms.length / 2)]!.toFixed(1)} ms per frame`);
  console.log(`  wrong per frame: ${perFrame.map((f) => f.cables - f.correct).join('')}`);
  // A video with a hand over the bench (`synth:video`'s `hand`): the frames it is in apart.
  const handIn = (k: number) => (truth.frames[k]!.scene as { hand?: unknown }).hand !== undefined;
  if (perFrame.some((_, k) => handIn(k)))
    for (const [label, frames] of [['with the hand in the picture', perFrame.filter((_, k) => handIn(k))], ['without', perFrame.filter((_, k) => !handIn(k))]] as const) {
      const part = (key: 'correct' | 'cables' | 'ok' | 'ok_right') => frames.reduce((a, f) => a + f[key], 0);
      const times = ms.filter((_, k) => handIn(k) === (label !== 'without')).sort((a, b) => a - b);
      console.log(`  ${label} (${frames.length} frames): ${part('correct')} of ${part('cables')} strictly correct, ok right ${part('ok_right')} of ${part('ok')}, median ${times[Math.floor(times.length / 2)]!.toFixed(1)} ms per frame`);
    }
  // Every frame's curves, to compare two versions of the code (`cmp`).
  if (values.save) writeFileSync(values.save, JSON.stringify(saved));
}
// In the app too, the colours are those an operator would pick on the video as shown (the
// first frame as decoded), unless `--spec-colours`.
const played = values.video ? resolve(values.video) : join(root, 'public', 'samples', 'live-demo');
let playedSpec = `${played}.harness.json`;
let pickedDir: string | null = null;
if (!values['spec-colours']) {
  const truth = readVideoTruth(`${played}.truth.json`);
  const [first] = await decodeVideoFrames(`${played}.webm`, truth.fps, 1);
  const picked = pickedOn(first!, truth.frames[0]!, validateSpec(JSON.parse(readFileSync(playedSpec, 'utf8'))));
  pickedDir = mkdtempSync(join(tmpdir(), 'dlo-live-spec-'));
  playedSpec = join(pickedDir, `${basename(played)}.harness.json`);
  writeFileSync(playedSpec, JSON.stringify(picked, null, 1));
}
const site = join(root, 'bench-out', 'live-site');
await build({ configFile: join(root, 'vite.config.ts'), mode: 'production', logLevel: 'warn', build: { outDir: site, emptyOutDir: true } });
const server = await serveDirectory(site);
const browser = await launchHeadless(['--autoplay-policy=no-user-gesture-required']);
const scores: LiveScore[] = [];
try {
  for (let i = 0; i < runs; i++) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
    await page.goto(server.url);
    if (values['px-per-d']) await page.getByTestId('px-per-d').fill(values['px-per-d']);
    if (values.paper) {
      await page.locator('summary', { hasText: 'Advanced' }).click();
      await page.getByTestId('paper').check();
    }
    // The bundled video with the spec file's colours is the app's own "Live demo".
    const s =
      values.video || !values['spec-colours'] ? scoreLive(await runLiveVideo(page, `${played}.webm`, playedSpec), `${played}.truth.json`) : scoreLive(await runLiveDemo(page));
    scores.push(s);
    console.log(`run ${i + 1}: ${s.frames} frames, ${s.frames_per_second.toFixed(1)} frames/s, median ${s.median_frame_ms.toFixed(0)} ms per frame (the engine ${s.median_engine_ms.toFixed(0)}), ${(100 * s.accuracy).toFixed(1)} % of cables strictly correct, ok right ${(100 * s.ok_right).toFixed(1)} %, ${s.lost_frames} frames with a cable estimated again`);
    await page.close();
  }
} finally {
  await browser.close();
  await server.close();
  if (pickedDir) rmSync(pickedDir, { recursive: true, force: true });
}
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;
console.log(`median of ${runs}: ${median(scores.map((s) => s.frames_per_second)).toFixed(1)} frames/s, ${median(scores.map((s) => s.median_frame_ms)).toFixed(0)} ms per frame (the engine ${median(scores.map((s) => s.median_engine_ms)).toFixed(0)}), ${(100 * median(scores.map((s) => s.accuracy))).toFixed(1)} % strictly correct per frame`);
const out = values.out ?? join(root, 'bench-out', 'live.json');
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify({ runs, scores }, null, 1));
console.log(`wrote ${out}`);
