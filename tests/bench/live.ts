// Live mode's speed and accuracy (issue 17; a benchmark, not a test): the built app in
// headless Chromium plays the bundled video of a harness being moved
// (public/samples/live-demo.webm, `npm run synth:video`), follows it to the end, and the
// live log is scored frame by frame against the video's truth. Repeated runs, medians.
// `--video DIR/NAME` plays another video from `npm run synth:video -- --out DIR --name NAME`
// (its .webm, .harness.json and .truth.json); `--paper` runs the paper's method.
//   npm run bench:live [-- --runs N --px-per-d P --video DIR/NAME --paper --out bench-out/live.json]

import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';
import { build } from 'vite';
import { serveDirectory } from '../../web/src/cli/serve.ts';
import { runLiveDemo, runLiveVideo, scoreLive, type LiveScore } from '../helpers/live.ts';

const { values } = parseArgs({ options: { runs: { type: 'string' }, 'px-per-d': { type: 'string' }, video: { type: 'string' }, paper: { type: 'boolean' }, out: { type: 'string' } } });
const runs = Number(values.runs ?? 3);
const root = join(import.meta.dirname, '..', '..');
const site = join(root, 'bench-out', 'live-site');
await build({ configFile: join(root, 'vite.config.ts'), mode: 'production', logLevel: 'warn', build: { outDir: site, emptyOutDir: true } });
const server = await serveDirectory(site);
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', headless: true, args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--autoplay-policy=no-user-gesture-required'] });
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
    const video = values.video && resolve(values.video);
    const s = video ? scoreLive(await runLiveVideo(page, `${video}.webm`, `${video}.harness.json`), `${video}.truth.json`) : scoreLive(await runLiveDemo(page));
    scores.push(s);
    console.log(`run ${i + 1}: ${s.frames} frames, ${s.frames_per_second.toFixed(1)} frames/s, median ${s.median_frame_ms.toFixed(0)} ms per frame (the engine ${s.median_engine_ms.toFixed(0)}), ${(100 * s.accuracy).toFixed(1)} % of cables strictly correct, ok right ${(100 * s.ok_right).toFixed(1)} %, ${s.lost_frames} frames with a cable estimated again`);
    await page.close();
  }
} finally {
  await browser.close();
  await server.close();
}
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;
console.log(`median of ${runs}: ${median(scores.map((s) => s.frames_per_second)).toFixed(1)} frames/s, ${median(scores.map((s) => s.median_frame_ms)).toFixed(0)} ms per frame (the engine ${median(scores.map((s) => s.median_engine_ms)).toFixed(0)}), ${(100 * median(scores.map((s) => s.accuracy))).toFixed(1)} % strictly correct per frame`);
const out = values.out ?? join(root, 'bench-out', 'live.json');
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify({ runs, scores }, null, 1));
console.log(`wrote ${out}`);
