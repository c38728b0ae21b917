// The browser app end to end: the built site (npm run build) served locally, driven in
// Debian's chromium by playwright-core. Screenshots of the main states go to tests/artifacts/screens/.

import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { CHROMIUM_PATH, launchHeadless } from '../../web/src/cli/chromium.ts';
import { build } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { FreeSpec, HarnessSpec, ResultFile, TruthFile, Vec2 } from '../../web/src/contract/types.ts';
import { decodePhoto } from '../../web/src/engine/driver.ts';
import { loadCore } from '../../web/src/engine/node.ts';
import { medianColor, type Viewport, imageToScreen } from '../../web/src/app/viewport.ts';
import { serveDirectory, type RunningServer } from '../../web/src/cli/serve.ts';
import { writeScene } from '../../web/src/cli/synth.ts';
import { readVideoTruth, runLiveDemo, runLiveVideo, scoreFrame, scoreLive, type LiveLog } from '../helpers/live.ts';
import { writeVideo } from '../../web/src/cli/synth-video.ts';
import { distanceTo, operatorClick } from '../helpers/operator.ts';

/** Polls for UI states: generous, since the other suites load both cores while these run. */
const WAIT = { timeout: 30_000, interval: 100 };
const CHROMIUM = CHROMIUM_PATH;
const SHOTS = 'tests/artifacts/screens';
const DEMO_PNG = 'public/samples/demo.png';
const demoSpec = JSON.parse(readFileSync('public/samples/demo.harness.json', 'utf8')) as HarnessSpec;
const FREE_PNG = 'public/samples/free-demo.png';
const freeSpec = JSON.parse(readFileSync('public/samples/free-demo.harness.json', 'utf8')) as FreeSpec;

let server: RunningServer;
let browser: Browser;

beforeAll(async () => {
  if (!existsSync(CHROMIUM)) throw new Error(`chromium not found at ${CHROMIUM}: run \`npm run setup\` (installs Debian's chromium) or set CHROMIUM_PATH`);
  // The same production build as `npm run build` (Vitest sets NODE_ENV=test, which Vite would honour).
  const env = process.env.NODE_ENV;
  process.env.NODE_ENV = 'production';
  try {
    await build({ configFile: 'vite.config.ts', mode: 'production', logLevel: 'warn', build: { outDir: '../tests/artifacts/site', emptyOutDir: true } });
  } finally {
    process.env.NODE_ENV = env;
  }
  server = await serveDirectory('tests/artifacts/site');
  // Chromium's own test camera, granted without a prompt, for live mode's camera path.
  browser = await launchHeadless(['--disable-background-networking', '--no-first-run', '--disable-extensions', '--use-fake-device-for-media-stream=device-count=2', '--use-fake-ui-for-media-stream']);
  mkdirSync(SHOTS, { recursive: true });
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

async function newPage(): Promise<{ context: BrowserContext; page: Page; errors: string[] }> {
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  return { context, page, errors };
}

const summary = (page: Page) => page.getByTestId('result-summary');

async function waitForResult(page: Page, timeout = 90_000): Promise<string> {
  await expect.poll(async () => (await summary(page).textContent()) ?? '', { timeout, interval: 200 }).toMatch(/\d+ \/ \d+ cables ok/);
  return (await summary(page).textContent())!;
}

/** Loads the bundled demo and waits for its result; returns the summary line. */
async function loadDemo(page: Page): Promise<string> {
  await page.getByTestId('load-demo').click();
  return waitForResult(page);
}

/** A fresh page on the app with the demo loaded and estimated. */
async function openDemo(): Promise<{ context: BrowserContext; page: Page; errors: string[]; shown: string }> {
  const opened = await newPage();
  await opened.page.goto(server.url);
  return { ...opened, shown: await loadDemo(opened.page) };
}

async function downloadText(page: Page, testid: string): Promise<string> {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId(testid).click()]);
  return readFileSync((await dl.path())!, 'utf8');
}

/** Screen point (relative to the page) of the centre of image pixel `px`. */
async function screenOf(page: Page, px: Vec2): Promise<Vec2> {
  const canvas = page.getByTestId('view');
  const view = JSON.parse((await canvas.getAttribute('data-view'))!) as Viewport;
  const box = (await canvas.boundingBox())!;
  const [x, y] = imageToScreen(view, [px[0] + 0.5, px[1] + 0.5]);
  return [box.x + x, box.y + y];
}

/** The result without what differs between runs (timings). */
function comparable(r: ResultFile) {
  return {
    image_size: r.image_size,
    mm_per_px: r.mm_per_px,
    frame: r.frame,
    cables: r.cables.map(({ elapsed_ms: _t, ...rest }) => rest),
  };
}

describe('browser app', () => {
  it('load demo → run: every cable gets a curve and the result equals the command line', async () => {
    const { context, page, errors, shown: text } = await openDemo();
    expect(await page.getByTestId('cable-row').count()).toBe(demoSpec.cables.length);
    await page.screenshot({ path: `${SHOTS}/demo-result.png` });

    const fromApp = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(fromApp.cables).toHaveLength(demoSpec.cables.length);
    for (const c of fromApp.cables) expect(c.polyline.length, `${c.id} has a curve`).toBeGreaterThan(1);
    expect(text).toBe(`${fromApp.cables.filter((c) => c.status === 'ok').length} / ${fromApp.cables.length} cables ok`);

    const out = join(mkdtempSync(join(tmpdir(), 'dlo-e2e-')), 'demo.result.json');
    execFileSync('bash', ['scripts/build-cli.sh', '--if-stale']);
    execFileSync('node', ['build/cli/estimate.mjs', '--spec', 'public/samples/demo.harness.json', '--image', DEMO_PNG, '--out', out], { stdio: 'pipe' });
    const fromCli = JSON.parse(readFileSync(out, 'utf8')) as ResultFile;
    expect(comparable(fromApp)).toEqual(comparable(fromCli));

    // CSV: a header and one row per polyline point; PNG: the photo's size.
    const csv = (await downloadText(page, 'export-csv')).trim().split('\n');
    expect(csv[0]).toBe('cable_id,label,status,index,x_px,y_px,x_mm,y_mm');
    expect(csv.length - 1).toBe(fromApp.cables.reduce((n, c) => n + c.polyline.length, 0));
    const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId('export-png').click()]);
    const png = readFileSync((await dl.path())!);
    expect(png.subarray(1, 4).toString()).toBe('PNG');
    expect([png.readUInt32BE(16), png.readUInt32BE(20)]).toEqual(fromApp.image_size);

    // Inspect: selecting a cable shows its status and critique history; debug layers draw.
    await page.getByTestId('cable-row').first().click({ position: { x: 5, y: 5 } });
    await expect.poll(() => page.getByTestId('details').textContent(), WAIT).toContain(fromApp.cables[0]!.status);
    for (const layer of ['skeleton', 'windows', 'mask', 'edges']) await page.getByTestId(`layer-${layer}`).check();
    await page.screenshot({ path: `${SHOTS}/demo-layers.png` });
    expect(fromApp.refinements && Object.values(fromApp.refinements).every(Boolean), 'the full pipeline by default').toBe(true);

    // The paper's method (Advanced): the demo's two black cables come out on one curve, and
    // the details say so.
    await page.locator('summary', { hasText: 'Advanced' }).click();
    await page.getByTestId('paper').check();
    await page.getByTestId('run').click();
    await expect.poll(() => page.getByTestId('progress-text').textContent(), { timeout: 90_000, interval: 200 }).toMatch(/the paper's method\)$/);
    const paper = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(Object.values(paper.refinements ?? {}).some(Boolean)).toBe(false);
    const flagged = paper.cables.findIndex((c) => c.shares_curve_with);
    expect(flagged, 'a cable flagged as sharing its curve').toBeGreaterThanOrEqual(0);
    expect(await page.getByTestId('cable-row').nth(flagged).getByTestId('cable-shared').count()).toBe(1);
    expect(await page.getByTestId('cable-shared').count()).toBe(paper.cables.filter((c) => c.shares_curve_with).length);
    await page.getByTestId('cable-row').nth(flagged).click({ position: { x: 5, y: 5 } });
    await expect.poll(() => page.getByTestId('details').textContent(), WAIT).toContain(`runs on the curve of ${paper.cables[flagged]!.shares_curve_with![0]!.id}`);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('fix a cable with a click: the wrong cable goes through the point, the point is in the saved spec, the others stay', async () => {
    const { context, page, errors } = await openDemo();
    // The paper's method gets one of the demo's two black cables wrong (they share a curve).
    await page.locator('summary', { hasText: 'Advanced' }).click();
    await page.getByTestId('paper').check();
    await page.getByTestId('run').click();
    await expect.poll(() => page.getByTestId('progress-text').textContent(), { timeout: 90_000, interval: 200 }).toMatch(/the paper's method\)$/);
    const before = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    const truth = JSON.parse(readFileSync('public/samples/demo.truth.json', 'utf8')) as TruthFile;
    const dPx = before.frame!.px_per_d / Math.hypot(before.frame!.matrix[0], before.frame!.matrix[1]);
    const wrong = before.cables.find((c) => operatorClick(truth.cables.find((t) => t.id === c.id)!.polyline, c.polyline, dPx) !== null)!;
    expect(wrong, 'a cable the paper gets wrong').toBeDefined();
    const at = operatorClick(truth.cables.find((t) => t.id === wrong.id)!.polyline, wrong.polyline, dPx)!;
    await page.getByTestId('cable-row').nth(before.cables.indexOf(wrong)).click({ position: { x: 5, y: 5 } });
    await page.getByTestId('via-mode').click();
    const [x, y] = await screenOf(page, [Math.floor(at[0]), Math.floor(at[1])]);
    await page.mouse.click(x, y);
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain(`${wrong.id}: estimated again through`);
    await expect.poll(async () => JSON.stringify((JSON.parse(await downloadText(page, 'export-json')) as ResultFile).cables.find((c) => c.id === wrong.id)!.polyline) !== JSON.stringify(wrong.polyline), WAIT).toBe(true);
    const after = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    const spec = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    const via = spec.cables.find((c) => c.id === wrong.id)!.via_px!;
    expect(via).toHaveLength(1);
    expect(Math.hypot(via[0]![0] - at[0], via[0]![1] - at[1])).toBeLessThan(1.5);
    expect(distanceTo(after.cables.find((c) => c.id === wrong.id)!.polyline, via[0]!)).toBeLessThanOrEqual(dPx / 2);
    for (const c of after.cables.filter((c) => c.id !== wrong.id)) expect(c.polyline, `${c.id} unchanged`).toEqual(before.cables.find((b) => b.id === c.id)!.polyline);
    await page.screenshot({ path: `${SHOTS}/via-fixed.png` });
    // Undo takes the point back out of the spec.
    await page.keyboard.press('Escape');
    await page.getByTestId('undo').click();
    const undone = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(undone.cables.find((c) => c.id === wrong.id)!.via_px).toBeUndefined();
    expect(errors).toEqual([]);
    await context.close();
  });

  it('free cables: clicking cable ends gives a free-cable spec with the colours under the clicks; the free-cable demo equals the command line', async () => {
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('image-input').setInputFiles(FREE_PNG);
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain('1200 × 800');
    await page.getByTestId('kind').selectOption('free');
    await page.getByTestId('diameter-px').fill('12');
    await page.getByTestId('diameter-px').press('Tab');
    const core = await loadCore();
    const decoded = decodePhoto(core, readFileSync(FREE_PNG));
    const rgba = new Uint8Array(decoded.width * decoded.height * 4);
    for (let i = 0; i < decoded.width * decoded.height; i++) rgba.set([decoded.rgb[3 * i]!, decoded.rgb[3 * i + 1]!, decoded.rgb[3 * i + 2]!, 255], 4 * i);
    const ends: Vec2[] = freeSpec.cables.slice(0, 2).map((c) => [Math.floor(c.start_px[0]), Math.floor(c.start_px[1])]);
    await page.getByTestId('mode-ends').click();
    for (const e of ends) {
      const [x, y] = await screenOf(page, e);
      await page.mouse.click(x, y);
    }
    await page.keyboard.press('Escape');
    const spec = JSON.parse(await downloadText(page, 'save-spec')) as FreeSpec;
    expect('connector' in spec).toBe(false);
    expect(spec.cable_diameter_px).toBe(12);
    expect(spec.cables.map((c) => c.start_px)).toEqual(ends.map(([x, y]) => [x + 0.5, y + 0.5]));
    expect(spec.cables.map((c) => c.color_rgb)).toEqual(ends.map(([x, y]) => medianColor(rgba, decoded.width, decoded.height, x, y, 2)));
    await page.getByTestId('run').click();
    await waitForResult(page);
    const clicked = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(clicked.free_cables).toBe(true);
    for (const c of clicked.cables) expect(c.polyline.length, `${c.id} has a curve`).toBeGreaterThan(1);

    await page.getByTestId('load-free-demo').click();
    await expect.poll(async () => (await summary(page).textContent()) ?? '', { timeout: 90_000, interval: 200 }).toMatch(new RegExp(`/ ${freeSpec.cables.length} cables ok`));
    await page.screenshot({ path: `${SHOTS}/free-demo-result.png` });
    const fromApp = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    const out = join(mkdtempSync(join(tmpdir(), 'dlo-e2e-')), 'free.result.json');
    execFileSync('bash', ['scripts/build-cli.sh', '--if-stale']);
    execFileSync('node', ['build/cli/estimate.mjs', '--spec', 'public/samples/free-demo.harness.json', '--image', FREE_PNG, '--out', out], { stdio: 'pipe' });
    expect(comparable(fromApp)).toEqual(comparable(JSON.parse(readFileSync(out, 'utf8')) as ResultFile));
    expect(errors).toEqual([]);
    await context.close();
  });

  it('clicking corners and picking colours yields the expected spec; reloading keeps the work', async () => {
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('image-input').setInputFiles(DEMO_PNG);
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain('1400 × 900');

    const corner = (c: Vec2): Vec2 => [Math.floor(c[0]), Math.floor(c[1])];
    const first = corner(demoSpec.connector.first_corner);
    const second = corner(demoSpec.connector.second_corner);
    await page.getByTestId('mode-corners').click();
    for (const c of [first, second]) {
      const [x, y] = await screenOf(page, c);
      await page.mouse.click(x, y);
    }
    await page.getByTestId('width-mm').fill(String(demoSpec.connector.width_mm));
    await page.getByTestId('width-mm').press('Tab');
    await page.getByTestId('diameter-mm').fill(String(demoSpec.cable_diameter_mm));
    await page.getByTestId('diameter-mm').press('Tab');

    // Pick two cables' colours on the photo: the expected value is the 5×5 median of the same decoded pixels.
    const core = await loadCore();
    const decoded = decodePhoto(core, readFileSync(DEMO_PNG));
    const rgba = new Uint8Array(decoded.width * decoded.height * 4);
    for (let i = 0; i < decoded.width * decoded.height; i++) rgba.set([decoded.rgb[3 * i]!, decoded.rgb[3 * i + 1]!, decoded.rgb[3 * i + 2]!, 255], 4 * i);
    const truth = JSON.parse(readFileSync('public/samples/demo.truth.json', 'utf8')) as TruthFile;
    const picks: Vec2[] = truth.cables.slice(0, 2).map((c) => {
      const p = c.polyline[Math.floor(c.polyline.length / 3)]!;
      return [Math.round(p[0]), Math.round(p[1])];
    });
    for (let k = 0; k < picks.length; k++) {
      await page.getByTestId('add-cable').click();
      await page.getByTestId('cable-pick').nth(k).click();
      const [x, y] = await screenOf(page, picks[k]!);
      await page.mouse.click(x, y);
    }
    await page.screenshot({ path: `${SHOTS}/annotated.png` });

    const spec = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(spec.connector.first_corner).toEqual([first[0] + 0.5, first[1] + 0.5]);
    expect(spec.connector.second_corner).toEqual([second[0] + 0.5, second[1] + 0.5]);
    expect(spec.connector.width_mm).toBe(demoSpec.connector.width_mm);
    expect(spec.cable_diameter_mm).toBe(demoSpec.cable_diameter_mm);
    expect(spec.cables.map((c) => c.id)).toEqual(['c1', 'c2']);
    expect(spec.cables.map((c) => c.color_rgb)).toEqual(picks.map(([x, y]) => medianColor(rgba, decoded.width, decoded.height, x, y, 2)));
    expect(spec.cables.every((c) => c.start_px === undefined)).toBe(true);

    // Drag the first start point: the spec gets start_px; undo takes it back.
    const n = spec.cables.length;
    const t = 1 / (n + 1);
    const a = spec.connector.first_corner;
    const b = spec.connector.second_corner;
    const s1: Vec2 = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    const [sx, sy] = await screenOf(page, [s1[0] - 0.5, s1[1] - 0.5]);
    await page.mouse.move(sx, sy);
    await page.mouse.down();
    await page.mouse.move(sx + 15, sy + 5, { steps: 5 });
    await page.mouse.up();
    const dragged = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(dragged.cables[0]!.start_px).toBeDefined();
    expect(dragged.cables[0]!.start_px![0]).toBeGreaterThan(s1[0] + 3);
    await page.getByTestId('undo').click();
    const undone = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(undone.cables[0]!.start_px).toBeUndefined();
    await page.getByTestId('redo').click();

    // Reload: the photo, the annotation and the override are still there.
    await page.waitForTimeout(600); // the session is saved 250 ms after the last edit
    await page.reload();
    await expect.poll(() => page.getByTestId('message').textContent(), { timeout: 30_000 }).toContain('restored demo.png');
    expect(await page.getByTestId('cable-row').count()).toBe(2);
    const restored = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(restored).toEqual(dragged);
    await page.screenshot({ path: `${SHOTS}/restored.png` });
    expect(errors).toEqual([]);
    await context.close();
  });

  it('the spec library keeps a harness type in the browser and applies it again', async () => {
    const { context, page, errors } = await openDemo();
    page.once('dialog', (d) => void d.accept('demo harness'));
    await page.getByTestId('library-save').click();
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain('kept "demo harness" in the library');
    // Edit the annotation, then take the kept spec back from the library.
    await page.getByTestId('cable-remove').first().click();
    await page.getByTestId('cable-remove').first().click();
    expect(await page.getByTestId('cable-row').count()).toBe(demoSpec.cables.length - 2);
    await page.getByTestId('library').selectOption('demo harness');
    await expect.poll(() => page.getByTestId('cable-row').count(), WAIT).toBe(demoSpec.cables.length);
    const spec = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    expect(spec.cables.map((c) => c.color_rgb)).toEqual(demoSpec.cables.map((c) => c.color_rgb));
    expect(spec.connector).toEqual(demoSpec.connector);
    // Loading from the library is one undoable step.
    await page.getByTestId('undo').click();
    expect(await page.getByTestId('cable-row').count()).toBe(demoSpec.cables.length - 2);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('bad input gets a specific message and nothing entered is lost', async () => {
    const { context, page } = await openDemo();
    const before = await downloadText(page, 'save-spec');
    const message = () => page.getByTestId('message').textContent();

    await page.getByTestId('image-input').setInputFiles({ name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('not a photo') });
    await expect.poll(message, WAIT).toContain('notes.txt: not an image');
    await page.getByTestId('image-input').setInputFiles({ name: 'broken.png', mimeType: 'image/png', buffer: Buffer.from('\x89PNG\r\n\x1a\n garbage') });
    await expect.poll(message, WAIT).toMatch(/broken\.png: cannot decode the image/);

    const bad = { ...demoSpec, connector: { ...demoSpec.connector, width_mm: 0 } };
    await page.getByTestId('spec-input').setInputFiles({ name: 'bad.harness.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
    await expect.poll(message, WAIT).toMatch(/bad\.harness\.json: connector\.width_mm.*unchanged/);
    await page.getByTestId('spec-input').setInputFiles({ name: 'half.json', mimeType: 'application/json', buffer: Buffer.from('{"version": 1, "conn') });
    await expect.poll(message, WAIT).toMatch(/half\.json: .*JSON/i);

    // A corner click outside the photo.
    await page.getByTestId('fit').click();
    await page.getByTestId('mode-corners').click();
    const box = (await page.getByTestId('view').boundingBox())!;
    await page.mouse.click(box.x + 3, box.y + 3);
    await expect.poll(message, WAIT).toMatch(/outside the 1400 × 900 photo; nothing was changed/);
    await page.screenshot({ path: `${SHOTS}/bad-input.png` });

    // Nothing was lost: the spec, the photo and the result are the same.
    expect(await downloadText(page, 'save-spec')).toBe(before);
    expect(await page.getByTestId('cable-row').count()).toBe(demoSpec.cables.length);
    await expect.poll(() => summary(page).textContent(), WAIT).toMatch(/cables ok/);
    await context.close();
  });

  it('a spec full of markup and script in every text field: nothing runs, the text shows as typed, after a reload too', async () => {
    const { context, page, errors } = await newPage();
    const violations: string[] = [];
    page.on('console', (m) => /Content.Security.Policy|Refused to/i.test(m.text()) && violations.push(m.text()));
    await page.goto(server.url);
    await loadDemo(page);
    const payloads = [
      '"><img src=x onerror="window.__pwned=1">',
      '<script>window.__pwned=2</script>',
      "'><svg onload=window.__pwned=3>",
      '${window.__pwned=4}&amp;<b>bold</b>',
    ];
    const hostile: HarnessSpec = {
      ...demoSpec,
      image: '<img src=x onerror=window.__pwned=5>.png',
      cables: demoSpec.cables.map((c, i) => ({ ...c, id: `${payloads[i % payloads.length]}#${i}`, label: payloads[(i + 1) % payloads.length]! })),
    };
    await page.getByTestId('spec-input').setInputFiles({ name: '<i>spec</i>.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(hostile)) });
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain('<i>spec</i>.json: 10 cables loaded');
    await page.getByTestId('run').click();
    // The rows' status fills in once the result for these ids is in.
    await expect.poll(() => page.getByTestId('cable-status').first().textContent(), { timeout: 90_000, interval: 200 }).toMatch(/ok|uncertain|failed/);
    await page.getByTestId('cable-row').nth(1).click({ position: { x: 5, y: 5 } });
    const check = async () => {
      // No payload became an element, an attribute outside its value, or ran.
      expect(await page.evaluate(() => (window as unknown as { __pwned?: number }).__pwned)).toBeUndefined();
      expect(await page.locator('img, svg, script:not([src]), [onerror], [onload], i').count()).toBe(0);
      const labels = await page.getByTestId('cable-label').evaluateAll((els) => els.map((e) => (e as HTMLInputElement).value));
      expect(labels).toEqual(hostile.cables.map((c) => c.label));
    };
    await check();
    expect(await page.getByTestId('details').textContent()).toContain(`(${hostile.cables[1]!.id})`);
    // The session (spec kept in IndexedDB) comes back after a reload and still runs nothing.
    await page.waitForTimeout(500);
    await page.reload();
    await expect.poll(() => page.getByTestId('cable-row').count(), WAIT).toBe(hostile.cables.length);
    await check();
    await page.screenshot({ path: `${SHOTS}/hostile-spec.png` });
    expect(violations, 'nothing even tried to run').toEqual([]);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a truncated photo is refused and leaves the photo, the annotation and the result as they were', async () => {
    const { context, page } = await openDemo();
    const specBefore = await downloadText(page, 'save-spec');
    const resultBefore = await downloadText(page, 'export-json');
    const core = await loadCore();
    const demo = decodePhoto(core, new Uint8Array(readFileSync(DEMO_PNG)));
    const jpeg = (core as unknown as { encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array }).encode_jpeg(demo.width, demo.height, demo.rgb, 90);
    await page.getByTestId('image-input').setInputFiles({ name: 'cut.jpg', mimeType: 'image/jpeg', buffer: Buffer.from(jpeg.subarray(0, jpeg.length >> 1)) });
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toMatch(/cut\.jpg: cannot decode the image: the JPEG file is truncated/);
    expect(await downloadText(page, 'save-spec')).toBe(specBefore);
    expect(await downloadText(page, 'export-json')).toBe(resultBefore);
    // The engine still holds the demo photo: running again gives the same result.
    await page.getByTestId('run').click();
    await waitForResult(page);
    expect(comparable(JSON.parse(await downloadText(page, 'export-json')) as ResultFile)).toEqual(comparable(JSON.parse(resultBefore) as ResultFile));
    // A diameter no photo can resolve: the message names the field (it once said nothing).
    await page.getByTestId('diameter-mm').fill('0.01');
    await page.getByTestId('diameter-mm').press('Enter');
    await page.getByTestId('run').click();
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toMatch(/estimation failed: cable_diameter_mm: 0\.01 mm is 0\.0\d+ px in this photo/);
    await context.close();
  });

  it('stays responsive during a long estimation of a 12-megapixel photo, and cancels', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'dlo-e2e-big-'));
    const files = await writeScene(dir, 'big', { seed: 5, width: 4000, height: 3000, n_cables: 11, px_per_mm: 9, background: 'marbled', clutter: 3 }, 90);
    const spec = JSON.parse(readFileSync(files.harness, 'utf8')) as HarnessSpec;
    writeFileSync(files.harness, JSON.stringify(spec));
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('image-input').setInputFiles(files.image);
    await expect.poll(() => page.getByTestId('message').textContent(), { timeout: 60_000 }).toContain('4000 × 3000');
    await page.getByTestId('spec-input').setInputFiles(files.harness);
    await page.getByTestId('px-per-d').fill('8');
    // The paper's method: its critique iterates most, so the run outlasts the checks below
    // even on a fast machine (the full pipeline can finish before Cancel is clicked).
    await page.locator('summary', { hasText: 'Advanced' }).click();
    await page.getByTestId('paper').check();
    await page.getByTestId('run').click();
    await expect.poll(() => page.getByTestId('cancel').isEnabled(), WAIT).toBe(true);

    // Progress arrives per critique iteration, not only per cable.
    await expect.poll(() => page.getByTestId('progress-text').textContent(), { timeout: 60_000 }).toMatch(/^cable \d+ \/ 11 \(c\d+\): iteration \d/);
    // While the worker estimates, the page handles a click and paints frames.
    const zoomBefore = await page.locator('#zoom-level').textContent();
    await page.getByTestId('zoom-in').click();
    const during = await page.evaluate(
      () =>
        new Promise<{ zoom: string; running: boolean; frames: number }>((resolve) => {
          let frames = 0;
          const tick = () => (++frames < 5 ? requestAnimationFrame(tick) : resolve({ zoom: document.getElementById('zoom-level')!.textContent!, running: !(document.querySelector('[data-testid=cancel]') as HTMLButtonElement).disabled, frames }));
          requestAnimationFrame(tick);
        }),
    );
    expect(during.running).toBe(true);
    expect(during.zoom).not.toBe(zoomBefore);
    expect(during.frames).toBe(5);
    await page.screenshot({ path: `${SHOTS}/long-run.png` });

    await page.getByTestId('cancel').click();
    await expect.poll(() => page.getByTestId('progress-text').textContent(), WAIT).toBe('cancelled');
    await expect.poll(() => page.getByTestId('run').isEnabled(), WAIT).toBe(true);

    // The fresh worker still has the photo: a quick run completes.
    await page.getByTestId('px-per-d').fill('2');
    await page.getByTestId('critique').uncheck();
    await page.getByTestId('run').click();
    await waitForResult(page, 120_000);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('shows a photo without waiting for opencv.js, and estimates once it has arrived', async () => {
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, serviceWorkers: 'block' });
    const page = await context.newPage();
    // opencv.js's module is held back until the photo is on screen.
    let release!: () => void;
    const released = new Promise<void>((resolve) => (release = resolve));
    let held = 0;
    await context.route(/\/assets\/opencv-[\w-]+\.wasm$/, async (route) => {
      held++;
      await released;
      await route.continue();
    });
    await page.goto(server.url);
    await page.getByTestId('image-input').setInputFiles(DEMO_PNG);
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toMatch(/demo\.png: \d+ × \d+ px/);
    expect(held, 'the module was requested and is still held').toBe(1);
    release();
    await loadDemo(page);
    await context.close();
  });

  it('live mode follows the bundled video of a moving harness frame by frame, and freezes on a frame that exports like a photo', async () => {
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    const log = await runLiveDemo(page);
    const score = scoreLive(log);
    // Speed is bench:live's business; here, that frames are followed and followed right.
    expect(score.frames, 'frames followed').toBeGreaterThanOrEqual(5);
    const times = log.frames.map((f) => f.media_time_s);
    expect(times.every((t, i) => i === 0 || t >= times[i - 1]!), 'frames in the order of the video').toBe(true);
    // Each frame's time splits into the engine's and the rest (capture, the way to the worker and back).
    expect(log.frames.every((f) => f.engine_ms > 0 && f.engine_ms <= f.elapsed_ms), 'engine time within the frame time').toBe(true);
    expect(score.accuracy, JSON.stringify(score.per_frame)).toBeGreaterThanOrEqual(0.75);
    expect(score.ok_right).toBeGreaterThanOrEqual(0.8);
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frames\/s.*frozen/);
    expect(await page.locator('#drop-hint').isHidden(), 'the empty-canvas hint is gone under the frames').toBe(true);
    // The frozen frame is the photo: its result exports, with the last frame's curves.
    const frozen = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    const last = log.frames[log.frames.length - 1]!;
    expect(frozen.cables.map((c) => c.polyline)).toEqual(last.cables.map((c) => c.polyline));
    expect(frozen.image_size).toEqual([640, 400]);
    await page.screenshot({ path: `${SHOTS}/live-frozen.png` });
    // The same video opened as a file, with its spec: followed as well.
    const fromFile = scoreLive(await runLiveVideo(page, 'public/samples/live-demo.webm', 'public/samples/live-demo.harness.json'));
    expect(fromFile.frames).toBeGreaterThanOrEqual(5);
    expect(fromFile.accuracy).toBeGreaterThanOrEqual(0.75);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('live mode follows a harness slid on the bench, connector and all, and a frozen frame keeps the corners where the connector went', async () => {
    // A video whose connector slides over 2 s, 8 mm along itself and back while 8 mm into the
    // picture, and stays there (`slide_mm`, half a loop: `motion_cycles`): however late a
    // loaded machine freezes, the frame frozen is one where the connector has gone.
    const dir = mkdtempSync(join(tmpdir(), 'dlo-slide-'));
    const files = await writeVideo(dir, 'slide', { frames: 60, fps: 30, seed: 5, config: { slide_mm: 16, motion_cycles: 0.5 } });
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('spec-input').setInputFiles(files.harness);
    await page.getByTestId('video-input').setInputFiles(files.video);
    // Frozen once the connector has gone 10 px (1.7 D) from its annotated place.
    const moved = (text: string | null) => {
      const m = /connector moved by (-?\d+), (-?\d+) px/.exec(text ?? '');
      return m ? Math.hypot(Number(m[1]), Number(m[2])) : 0;
    };
    await expect.poll(async () => moved(await page.getByTestId('live-status').textContent()), { timeout: 60_000, interval: 50 }).toBeGreaterThanOrEqual(10);
    await page.getByTestId('live-freeze').click();
    await page.screenshot({ path: `${SHOTS}/live-slid.png` });
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frozen/);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId('live-log').click()]);
    const log = JSON.parse(readFileSync((await dl.path())!, 'utf8')) as LiveLog;
    const score = scoreLive(log, files.truth);
    expect(score.accuracy, JSON.stringify(score.per_frame)).toBeGreaterThanOrEqual(0.75);
    expect(log.frames.every((f) => f.connector_found === true)).toBe(true);
    // The frozen frame's annotation has the corners where the connector went, and Run on it
    // gets its cables right.
    const last = log.frames[log.frames.length - 1]!;
    const shift = last.connector_shift_px!;
    expect(Math.hypot(...shift)).toBeGreaterThanOrEqual(9.5);
    // Where the connector is in the frame frozen, by its truth: every cable starts at the
    // connector, so their starts moved as it did. A frame labelled with a later frame's time
    // (captured after the video moved on) would not match.
    const truth = readVideoTruth(files.truth);
    const k = Math.min(truth.frames.length - 1, Math.round(last.media_time_s * truth.fps));
    const starts = (f: number) => truth.frames[f]!.cables.map((c) => c.polyline[0]!);
    const truthShift = [0, 1].map((i) => starts(k).reduce((a, p, j) => a + p[i]! - starts(0)[j]![i]!, 0) / starts(k).length);
    expect(Math.hypot(shift[0]! - truthShift[0]!, shift[1]! - truthShift[1]!), `frame ${k}: found ${shift}, truth ${truthShift}`).toBeLessThanOrEqual(1.5);
    const annotated = JSON.parse(readFileSync(files.harness, 'utf8')) as HarnessSpec;
    const saved = JSON.parse(await downloadText(page, 'save-spec')) as HarnessSpec;
    for (const c of ['first_corner', 'second_corner'] as const)
      for (const i of [0, 1]) expect(saved.connector[c][i]).toBeCloseTo(annotated.connector[c][i]! + shift[i]!, 6);
    await page.getByTestId('run').click();
    await waitForResult(page);
    // Run on the frozen frame starts every cable at the moved connector: where the frame's
    // truth starts it, within a diameter (at the annotated corners they would be 10 px and
    // more away). How many cables then come out right hangs on the frame, not on the
    // corners: VP8's losses take a brown cable along a red one's shaded border in frames
    // whose raw render gets all six (README, "Live mode").
    const again = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(again.cables.length).toBe(truth.frames[k]!.cables.length);
    const dPx = truth.frames[k]!.D_px;
    for (const c of again.cables) {
      const start = truth.frames[k]!.cables.find((t) => t.id === c.id)!.polyline[0]!;
      expect(Math.hypot(c.polyline[0]![0] - start[0], c.polyline[0]![1] - start[1]), `frame ${k}, ${c.id}`).toBeLessThanOrEqual(dPx);
    }
    expect(scoreFrame(again.cables, truth, k).correct, `frame ${k}`).toBeGreaterThanOrEqual(again.cables.length - 2);
    expect(errors).toEqual([]);
    await context.close();
  }, 120_000);

  it('live mode marks the cables a hand lies across occluded, in the cable table and the live log, and never ok', async () => {
    // Development seed 127's arm across the middle of eight cables, in from frame 5 to 55.
    const dir = mkdtempSync(join(tmpdir(), 'dlo-hand-'));
    const hand = { from: [560, -60], to: [380, 250], width_px: 70, frames: [5, 55] };
    const files = await writeVideo(dir, 'hand', { frames: 60, fps: 30, seed: 127, config: { n_cables: 8, hand } });
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('spec-input').setInputFiles(files.harness);
    await page.getByTestId('video-input').setInputFiles(files.video);
    // The status line and the cable table say so on the same frame.
    await expect.poll(() => page.getByTestId('live-status').textContent(), { timeout: 60_000, interval: 50 }).toMatch(/under something new on the bench \(a hand\?\), not ok: c\d/);
    await expect.poll(() => page.getByTestId('cable-occluded').count(), WAIT).toBeGreaterThan(0);
    await page.getByTestId('live-freeze').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frozen/);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId('live-log').click()]);
    const log = JSON.parse(readFileSync((await dl.path())!, 'utf8')) as LiveLog;
    const flagged = log.frames.flatMap((f) => f.cables.filter((c) => c.occluded));
    expect(flagged.length).toBeGreaterThan(0);
    expect(flagged.every((c) => c.status !== 'ok')).toBe(true);
    // Before the hand comes in, nothing is under anything.
    const before = log.frames.filter((f) => Math.round(f.media_time_s * 30) <= hand.frames[0]!);
    expect(before.flatMap((f) => f.cables.filter((c) => c.occluded))).toEqual([]);
    expect(errors).toEqual([]);
    await context.close();
  }, 120_000);

  it('live mode follows loose cables moved on the bench from their new ends, and a frozen frame keeps the starts where they went', async () => {
    // A free-cable video (development seed 94): each cable slides and turns its own way over
    // 2 s and stays there (half a loop of `motion_px`, `motion_deg`).
    const dir = mkdtempSync(join(tmpdir(), 'dlo-free-live-'));
    const files = await writeVideo(dir, 'free', { frames: 60, fps: 30, seed: 94, config: { free: true, motion_px: 30, motion_cycles: 0.5 } });
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    const log = await runLiveVideo(page, files.video, files.harness);
    const score = scoreLive(log, files.truth);
    expect(score.accuracy, JSON.stringify(score.per_frame)).toBeGreaterThanOrEqual(0.6);
    // The frozen frame's annotation: each cable's start where its end went, by the truth of
    // the frame frozen (the annotated starts are farther from it, for the cables that moved).
    const truth = readVideoTruth(files.truth);
    const k = Math.min(truth.frames.length - 1, Math.round(log.frames[log.frames.length - 1]!.media_time_s * truth.fps));
    const dPx = truth.frames[k]!.D_px;
    const annotated = JSON.parse(readFileSync(files.harness, 'utf8')) as FreeSpec;
    const saved = JSON.parse(await downloadText(page, 'save-spec')) as FreeSpec;
    const end = (id: string) => truth.frames[k]!.cables.find((c) => c.id === id)!.polyline[0]!;
    const off = (p: Vec2, q: Vec2) => Math.hypot(p[0] - q[0], p[1] - q[1]);
    const moved = annotated.cables.filter((c) => off(c.start_px, end(c.id)) > dPx);
    expect(moved.length, `frame ${k}`).toBeGreaterThanOrEqual(2);
    const near = moved.filter((c) => off(saved.cables.find((s) => s.id === c.id)!.start_px, end(c.id)) <= dPx);
    expect(near.length, `frame ${k}: ${moved.map((c) => c.id)} moved`).toBeGreaterThanOrEqual(moved.length - 1);
    // Run on the frozen frame starts there.
    await page.getByTestId('run').click();
    await waitForResult(page);
    const again = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(scoreFrame(again.cables, truth, k).correct, `frame ${k}`).toBeGreaterThanOrEqual(again.cables.length - 2);
    expect(errors).toEqual([]);
    await context.close();
  }, 120_000);

  it('a video that cannot play says so, in a preview as in live mode, and leaves the photo and its result as they were', async () => {
    const { context, page } = await newPage();
    await page.goto(server.url);
    // No annotation yet: a preview, which says the video cannot play.
    await page.getByTestId('video-input').setInputFiles({ name: 'clip.webm', mimeType: 'video/webm', buffer: Buffer.from('not a video at all') });
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toMatch(/live: the video could not be played/);
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/stopped before any frame/);
    const before = await loadDemo(page);
    const result = await downloadText(page, 'export-json');
    await page.getByTestId('video-input').setInputFiles({ name: 'clip.webm', mimeType: 'video/webm', buffer: Buffer.from('not a video at all') });
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toMatch(/live: the video could not be played/);
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/stopped before any frame/);
    expect(await summary(page).textContent()).toBe(before);
    expect(await downloadText(page, 'export-json')).toBe(result);
    await context.close();
  });

  it('live mode follows a camera until Freeze, which keeps the last frame as the photo', async () => {
    const { context, page, errors } = await openDemo();
    await page.getByTestId('live-camera').click();
    // Chromium's test camera shows no harness: the frames are followed all the same.
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/live: ([3-9]|\d\d+) frames/);
    await page.getByTestId('live-freeze').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frozen$/);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.getByTestId('live-log').click()]);
    const log = JSON.parse(readFileSync((await dl.path())!, 'utf8')) as { frames: { cables: unknown[] }[] };
    expect(log.frames.length).toBeGreaterThanOrEqual(3);
    expect(log.frames.every((f) => f.cables.length === demoSpec.cables.length)).toBe(true);
    const frozen = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(frozen.image_size).not.toEqual(JSON.parse(readFileSync('public/samples/demo.truth.json', 'utf8')).image_size);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a camera without an annotation is a preview: Freeze keeps a frame to annotate, and Run estimates that frame', async () => {
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    await page.getByTestId('live-camera').click();
    // Nothing is estimated and nothing complains that the spec is missing.
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/live preview: ([3-9]|\d\d+) frames of \d+ × \d+, nothing estimated/);
    expect(await page.getByTestId('message').textContent()).not.toContain('not complete');
    await page.getByTestId('live-freeze').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frozen on a frame of \d+ × \d+/);
    const [w, h] = /(\d+) × (\d+)/.exec((await page.getByTestId('live-status').textContent())!)!.slice(1).map(Number) as Vec2;
    expect(await page.getByTestId('live-log').isDisabled()).toBe(true);
    // Annotate the frozen frame (Chromium's test camera shows no harness) and run: the
    // worker estimates that frame, at its size.
    await page.getByTestId('mode-corners').click();
    for (const c of [[Math.round(w * 0.1), Math.round(h * 0.3)], [Math.round(w * 0.1), Math.round(h * 0.6)]] as Vec2[]) {
      const [x, y] = await screenOf(page, c);
      await page.mouse.click(x, y);
    }
    await page.getByTestId('add-cable').click();
    await page.getByTestId('cable-pick').nth(0).click();
    const [px, py] = await screenOf(page, [Math.round(w * 0.5), Math.round(h * 0.5)]);
    await page.mouse.click(px, py);
    await page.getByTestId('run').click();
    await waitForResult(page);
    const result = JSON.parse(await downloadText(page, 'export-json')) as ResultFile;
    expect(result.image_size).toEqual([w, h]);
    // The frozen frame is kept with the session like an opened photo.
    await page.reload();
    await expect.poll(() => page.getByTestId('message').textContent(), WAIT).toContain('restored camera.frame.png and its annotation');
    await page.getByTestId('run').click();
    await waitForResult(page);
    expect((JSON.parse(await downloadText(page, 'export-json')) as ResultFile).image_size).toEqual([w, h]);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('lists the cameras once one is in use, and follows the one chosen', async () => {
    const { context, page, errors } = await newPage();
    await page.goto(server.url);
    const cameras = page.getByTestId('live-camera-device');
    await page.getByTestId('live-camera').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/live preview: [1-9]\d* frames/);
    // The browser's two test cameras, named now that the page may use one; the one in use chosen.
    await expect.poll(() => cameras.locator('option').count(), WAIT).toBe(3);
    expect(await cameras.isVisible()).toBe(true);
    const [first, second] = (await cameras.locator('option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value))).slice(1);
    expect(await cameras.inputValue()).toBe(first);
    await page.getByTestId('live-freeze').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/frozen/);
    await cameras.selectOption(second!);
    await page.getByTestId('live-camera').click();
    await expect.poll(() => page.getByTestId('live-status').textContent(), WAIT).toMatch(/live preview: [1-9]\d* frames/);
    // The track in use is the one chosen (the list shows the camera in use).
    expect(await cameras.inputValue()).toBe(second);
    await page.getByTestId('live-freeze').click();
    expect(errors).toEqual([]);
    await context.close();
  });

  it('works with the network cut after the first visit (service worker)', async () => {
    const { context, page } = await newPage();
    await page.goto(server.url);
    // The first visit registers the service worker, which caches the whole site.
    await expect.poll(() => page.evaluate(() => navigator.serviceWorker.getRegistrations().then((r) => r.some((x) => x.active !== null))), { timeout: 60_000 }).toBe(true);
    await expect.poll(() => page.evaluate(() => navigator.serviceWorker.controller !== null), { timeout: 30_000 }).toBe(true);
    await context.setOffline(true);
    await page.reload();
    await loadDemo(page);
    await page.screenshot({ path: `${SHOTS}/offline.png` });
    await context.close();
  });
});
