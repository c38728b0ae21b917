// The app's first seconds in Chromium (issue 17; a benchmark, not a test): the built site
// served locally, each visit in a fresh browser profile (nothing cached) and then again in
// the same profile (the second visit: HTTP, service-worker and compiled-code caches warm).
// Measured in the page (performance.now(), the DOM polled every animation frame), so that
// any version of the app can be measured:
//   photo   the first photo, chosen in the file input right after the page loaded, to the
//           message that it is on screen (set as it is drawn)
//   demo    opening /?demo to the demo's result summary
//   rerun   Run pressed again on the demo to its result summary
// With `--against DIR` (a checkout of other code with node_modules: e.g. a worktree) its
// site is built too and both are measured alternately, visit by visit.
//   npm run bench:app [-- --runs N --against DIR --photo FILE --out bench-out/app-load.json]

import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { chromium, type Page } from 'playwright-core';
import { serveDirectory, type RunningServer } from '../../web/src/cli/serve.ts';
import { CHROMIUM_PATH } from '../../web/src/cli/chromium.ts';

const { values } = parseArgs({ options: { runs: { type: 'string' }, against: { type: 'string' }, photo: { type: 'string' }, out: { type: 'string' } } });
const runs = Number(values.runs ?? 5);
const root = join(import.meta.dirname, '..', '..');
const CHROMIUM = CHROMIUM_PATH;
const realPhoto = join(root, '..', 'shared', 'data', 'real', 'wh1_pinkblue.jpeg');
const photo = resolve(values.photo ?? (existsSync(realPhoto) ? realPhoto : join(root, 'public/samples/demo.png')));
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;

/** Builds `dir`'s site with its own Vite config into a temporary folder. */
function buildSite(dir: string): string {
  const out = mkdtempSync(join(tmpdir(), 'dlo-site-'));
  execFileSync(join(dir, 'node_modules/.bin/vite'), ['build', '--logLevel', 'error', '--outDir', out, '--emptyOutDir'], { cwd: dir, stdio: 'inherit' });
  return out;
}

/** performance.now() in the page at the first animation frame where `testid`'s text matches `pattern`. */
async function shownAt(page: Page, testid: string, pattern: RegExp): Promise<number> {
  const handle = await page.waitForFunction(
    ([id, source]) => (new RegExp(source as string).test(document.querySelector(`[data-testid="${id}"]`)?.textContent ?? '') ? performance.now() : 0),
    [testid, pattern.source] as const,
    { timeout: 120_000, polling: 'raf' },
  );
  return (await handle.jsonValue()) as number;
}

/** performance.now() in the page when the element's `event` next fires (capture phase). */
async function armEvent(page: Page, selector: string, event: string): Promise<() => Promise<number>> {
  await page.evaluate(
    ([sel, ev]) => document.querySelector(sel as string)!.addEventListener(ev as string, () => ((window as unknown as { dloAt: number }).dloAt = performance.now()), { capture: true, once: true }),
    [selector, event] as const,
  );
  return async () => (await (await page.waitForFunction(() => (window as unknown as { dloAt?: number }).dloAt)).jsonValue()) as number;
}

async function visit(url: string, profile: string): Promise<{ photo: number; demo: number; rerun: number }> {
  const launch = () =>
    chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      viewport: { width: 1400, height: 900 },
      args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--disable-background-networking', '--no-first-run', '--disable-extensions'],
    });
  const context = await launch();
  try {
    const page = context.pages()[0] ?? (await context.newPage());
    await page.goto(url, { waitUntil: 'load' });
    const chosen = await armEvent(page, '#image-input', 'change');
    await page.setInputFiles('#image-input', photo);
    const drawn = await shownAt(page, 'message', /\d+ × \d+ px/);
    const photoMs = drawn - (await chosen());
    await page.goto(`${url}?demo`, { waitUntil: 'commit' });
    const demo = await shownAt(page, 'result-summary', /cables ok/);
    await page.evaluate(() => (document.querySelector('[data-testid="result-summary"]')!.textContent = ''));
    const pressed = await armEvent(page, '#run', 'click');
    await page.getByTestId('run').click();
    const rerun = (await shownAt(page, 'result-summary', /cables ok/)) - (await pressed());
    return { photo: photoMs, demo, rerun };
  } finally {
    await context.close();
  }
}

type Visit = Awaited<ReturnType<typeof visit>>;
const sites: { name: string; dir: string; server?: RunningServer; first: Visit[]; second: Visit[] }[] = [{ name: 'this code', dir: root, first: [], second: [] }];
if (values.against) sites.push({ name: resolve(values.against), dir: resolve(values.against), first: [], second: [] });
if (!existsSync(CHROMIUM)) throw new Error(`chromium not found at ${CHROMIUM}: run \`npm run setup\` or set CHROMIUM_PATH`);
for (const s of sites) s.server = await serveDirectory(buildSite(s.dir));
console.log(`photo: ${photo}; median of ${runs} visits per site, ms`);
for (let i = 0; i < runs; i++)
  for (const s of sites) {
    const profile = mkdtempSync(join(tmpdir(), 'dlo-profile-'));
    try {
      s.first.push(await visit(s.server!.url, profile));
      s.second.push(await visit(s.server!.url, profile));
    } finally {
      rmSync(profile, { recursive: true, force: true });
    }
  }
const rows = sites.flatMap((s) =>
  (['first', 'second'] as const).map((k) => ({
    site: s.name,
    visit: k,
    photo_ms: median(s[k].map((v) => v.photo)),
    demo_ms: median(s[k].map((v) => v.demo)),
    rerun_ms: median(s[k].map((v) => v.rerun)),
  })),
);
console.log(`${'site'.padEnd(30)} ${'visit'.padEnd(7)} ${'photo'.padStart(8)} ${'demo'.padStart(8)} ${'rerun'.padStart(8)}`);
for (const r of rows) console.log(`${r.site.slice(-30).padEnd(30)} ${r.visit.padEnd(7)} ${r.photo_ms.toFixed(0).padStart(8)} ${r.demo_ms.toFixed(0).padStart(8)} ${r.rerun_ms.toFixed(0).padStart(8)}`);
for (const s of sites) await s.server!.close();
const out = values.out ?? join(root, 'bench-out', 'app-load.json');
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify({ runs, photo, rows, visits: sites.map((s) => ({ site: s.name, first: s.first, second: s.second })) }, null, 1));
console.log(`wrote ${out}`);
