// The command line: one photo, a batch, and every kind of bad input getting one clear line.

import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, writeFileSync, copyFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { validateResult } from '../web/src/contract/validate.ts';
import { runCli, writeMutatedSpec } from './helpers/cli.ts';
import { renderScene } from './helpers/scenes.ts';
import { loadCore } from '../web/src/engine/node.ts';

let dir: string;
let spec: Record<string, any>;

const run = runCli;
const writeSpec = (name: string, mutate: (s: any) => void) => writeMutatedSpec(dir, spec, name, mutate);

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 'dlo-cli-'));
  const sc = await renderScene({ seed: 5, n_cables: 4, repeated_colors: false, colors: ['red', 'blue', 'green', 'yellow'] });
  writeFileSync(join(dir, 'scene.png'), sc.png);
  spec = { ...sc.spec, image: 'scene.png' };
  writeFileSync(join(dir, 'scene.harness.json'), JSON.stringify(spec));
  writeFileSync(join(dir, 'scene.truth.json'), JSON.stringify(sc.truth));
});

describe('estimate one photo', () => {
  it('--via puts a cable through a pixel and names what it cannot read', async () => {
    const out = join(dir, 'via.result.json');
    const truth = JSON.parse(readFileSync(join(dir, 'scene.truth.json'), 'utf8')) as { cables: { id: string; polyline: [number, number][] }[] };
    const t = truth.cables[1]!;
    const p = t.polyline[Math.floor(t.polyline.length / 2)]!;
    const args = ['--spec', join(dir, 'scene.harness.json'), '--image', join(dir, 'scene.png'), '--out', out];
    const r = await run([...args, '--via', `${t.id}:${p[0]},${p[1]}`]);
    expect(r.code).toBe(0);
    const res = validateResult(JSON.parse(readFileSync(out, 'utf8')));
    const curve = res.cables.find((c) => c.id === t.id)!.polyline;
    const dPx = res.frame!.px_per_d / Math.hypot(res.frame!.matrix[0], res.frame!.matrix[1]);
    expect(Math.min(...curve.map((q) => Math.hypot(q[0] - p[0], q[1] - p[1])))).toBeLessThanOrEqual(dPx / 2 + dPx * 0.9);
    expect(res.cables.every((c) => c.confidence !== undefined && c.confidence >= 0 && c.confidence <= 1)).toBe(true);
    const bad = await run([...args, '--via', 'c1:12x']);
    expect([bad.code, bad.err[0]]).toEqual([2, 'error: --via must be ID:X,Y (a cable id and a pixel), got "c1:12x"']);
    const unknown = await run([...args, '--via', 'c99:10,10']);
    expect(unknown.code).toBe(2);
    expect(unknown.err[0]).toMatch(/^error: --via: "c99" is not a cable of the spec/);
  });

  it('writes a contract result and prints one line per cable and a summary', async () => {
    const out = join(dir, 'one.result.json');
    const r = await run(['--spec', join(dir, 'scene.harness.json'), '--image', join(dir, 'scene.png'), '--out', out, '--algorithm', 'fwp', '--score', join(dir, 'scene.truth.json')]);
    expect(r.err).toEqual([]);
    expect(r.code).toBe(0);
    const res = validateResult(JSON.parse(readFileSync(out, 'utf8')));
    expect(res.cables).toHaveLength(4);
    expect(res.algorithm).toBe('fwp');
    expect(res.critique).toBe(true);
    expect(r.out.filter((l) => /^\s+c\d/.test(l))).toHaveLength(4);
    expect(r.out.at(-1)).toMatch(/4 cables: \d ok, \d uncertain, \d failed( \(\d sharing a curve with a cable of their colour\))? in [\d.]+ ms; correct \d\/4/);
  });

  it('runs the full pipeline by default, the paper\'s method with --paper, and switches single refinements off with --without', async () => {
    const args = (out: string) => ['--spec', join(dir, 'scene.harness.json'), '--image', join(dir, 'scene.png'), '--out', join(dir, out), '--no-critique'];
    const refinements = (out: string) => JSON.parse(readFileSync(join(dir, out), 'utf8')).refinements as Record<string, boolean>;
    expect((await run(args('d.json'))).code).toBe(0);
    expect(Object.values(refinements('d.json')).every(Boolean)).toBe(true);
    const paper = await run([...args('p.json'), '--paper']);
    expect(paper.code).toBe(0);
    expect(paper.out.at(-1)).toMatch(/\(the paper's method\)$/);
    expect(Object.values(refinements('p.json')).some(Boolean)).toBe(false);
    expect((await run([...args('w.json'), '--without', 'local_fit,centre_snap'])).code).toBe(0);
    expect(Object.entries(refinements('w.json')).filter(([, on]) => !on).map(([k]) => k).sort()).toEqual(['centre_snap', 'local_fit', 'local_fit_span']); // local_fit_span refines local_fit
    const stages = JSON.parse(readFileSync(join(dir, 'w.json'), 'utf8')).pipeline;
    expect(stages.output_curve).toEqual({ local_fit: 'off', anchor_start: true, centre_snap: false });
    const bad = await run([...args('x.json'), '--without', 'local_fit,nope']);
    expect(bad.code).toBe(2);
    expect(bad.err[0]).toMatch(/^error: --without: "nope" is not a refinement \(known: mirror_canonical, background_colors, shading_rays, /);
    expect((await run([...args('x.json'), '--paper', '--without', 'local_fit'])).err[0]).toMatch(/--paper is the paper's method/);
  });

  it('honours --no-critique and --px-per-d', async () => {
    const out = join(dir, 'nc.result.json');
    const r = await run(['--spec', join(dir, 'scene.harness.json'), '--image', join(dir, 'scene.png'), '--out', out, '--no-critique', '--px-per-d', '3']);
    expect(r.code).toBe(0);
    const res = JSON.parse(readFileSync(out, 'utf8'));
    expect(res.critique).toBe(false);
    expect(res.px_per_d).toBe(3);
    for (const c of res.cables) expect(c.iterations).toBe(1);
  });
});

describe('bad input: one line naming the problem, non-zero exit, no trace', () => {
  const image = () => join(dir, 'scene.png');
  const cases: [string, () => string[], RegExp][] = [
    ['missing image', () => ['--spec', join(dir, 'scene.harness.json'), '--image', join(dir, 'nope.png'), '--out', join(dir, 'x.json')], /image not found: .*nope\.png/],
    ['corrupt image', () => {
      const p = join(dir, 'corrupt.png');
      writeFileSync(p, readFileSync(image()).subarray(0, 2000));
      return ['--spec', join(dir, 'scene.harness.json'), '--image', p, '--out', join(dir, 'x.json')];
    }, /cannot decode the image: the PNG file is truncated/],
    ['not an image', () => {
      const p = join(dir, 'text.png');
      writeFileSync(p, 'hello');
      return ['--spec', join(dir, 'scene.harness.json'), '--image', p, '--out', join(dir, 'x.json')];
    }, /not an image this app reads/],
    ['missing spec', () => ['--spec', join(dir, 'none.json'), '--image', image(), '--out', join(dir, 'x.json')], /spec not found/],
    ['spec not JSON', () => {
      const p = join(dir, 'bad.harness.json');
      writeFileSync(p, '{ nope');
      return ['--spec', p, '--image', image(), '--out', join(dir, 'x.json')];
    }, /bad\.harness\.json: is not valid JSON/],
    ['corner outside the photo', () => ['--spec', writeSpec('out.json', (s) => (s.connector.first_corner = [5000, 10])), '--image', image(), '--out', join(dir, 'x.json')], /connector\.first_corner: \(5000, 10\) is outside the 640×480 photo/],
    ['zero connector width', () => ['--spec', writeSpec('w0.json', (s) => (s.connector.width_mm = 0)), '--image', image(), '--out', join(dir, 'x.json')], /connector\.width_mm: must be greater than 0/],
    ['no cables', () => ['--spec', writeSpec('nc.json', (s) => (s.cables = [])), '--image', image(), '--out', join(dir, 'x.json')], /cables: must list at least one cable/],
    ['colour out of range', () => ['--spec', writeSpec('col.json', (s) => (s.cables[2].color_rgb = [0, 256, 0])), '--image', image(), '--out', join(dir, 'x.json')], /cables\[2\]\.color_rgb\[1\]: must be an integer 0–255, got 256/],
    ['px/D out of range', () => ['--spec', join(dir, 'scene.harness.json'), '--image', image(), '--out', join(dir, 'x.json'), '--px-per-d', '12'], /--px-per-d must be between 2 and 8, got 12/],
    ['px/D not a number', () => ['--spec', join(dir, 'scene.harness.json'), '--image', image(), '--out', join(dir, 'x.json'), '--px-per-d', 'four'], /--px-per-d must be a number/],
    ['unknown algorithm', () => ['--spec', join(dir, 'scene.harness.json'), '--image', image(), '--out', join(dir, 'x.json'), '--algorithm', 'cnn'], /--algorithm must be fwp or bwp/],
    ['unknown option', () => ['--spce', 'x'], /Unknown option '--spce'/],
    ['missing arguments', () => ['--spec', join(dir, 'scene.harness.json')], /--spec, --image and --out are required/],
  ];
  it.each(cases)('%s', async (_name, args, message) => {
    const r = await run(args());
    expect(r.code).not.toBe(0);
    expect(r.err[0]).toMatch(/^error: /);
    expect(r.err.join('\n')).toMatch(message);
    expect(r.err.join('\n')).not.toMatch(/\n\s+at /); // no stack trace
  });

  it('a real process exits 1 with one line on a corrupt image (no opencv.js source dump)', () => {
    const p = join(dir, 'corrupt2.jpg');
    writeFileSync(p, Buffer.from([0xff, 0xd8, 0xff, 0xe0, 1, 2, 3]));
    // The command users run: the bundled JavaScript (rebuilt here when a source is newer).
    spawnSync('bash', ['scripts/build-cli.sh', '--if-stale'], { stdio: 'inherit' });
    const r = spawnSync('node', ['build/cli/estimate.mjs', '--spec', join(dir, 'scene.harness.json'), '--image', p, '--out', join(dir, 'x.json')], { encoding: 'utf8' });
    expect(r.status).toBe(1);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(r.stderr).toMatch(/^error: cannot decode the image/);
  });
});

describe('batch', () => {
  it('runs every spec in a folder, prints progress per image and a summary, and keeps going after a failure', async () => {
    const b = mkdtempSync(join(tmpdir(), 'dlo-batch-'));
    for (const n of ['a', 'b']) {
      copyFileSync(join(dir, 'scene.png'), join(b, `${n}.png`));
      writeFileSync(join(b, `${n}.harness.json`), JSON.stringify({ ...spec, image: `${n}.png` }));
      copyFileSync(join(dir, 'scene.truth.json'), join(b, `${n}.truth.json`));
    }
    writeFileSync(join(b, 'c.png'), 'broken');
    writeFileSync(join(b, 'c.harness.json'), JSON.stringify({ ...spec, image: 'c.png' }));
    const outDir = join(b, 'out');
    const r = await run(['--batch', b, '--out-dir', outDir, '--algorithm', 'fwp']);
    expect(r.out[0]).toMatch(/^\[1\/3\] a: 4 cables: .*correct/);
    expect(r.out[1]).toMatch(/^\[2\/3\] b: /);
    expect(r.out[2]).toMatch(/^\[3\/3\] c: error: cannot decode the image/);
    expect(r.out[3]).toMatch(/^done: 2\/3 images estimated in .* s; \d+\/8 cables correct/);
    expect(r.code).toBe(1);
    expect(existsSync(join(outDir, 'a.result.json'))).toBe(true);
    expect(existsSync(join(outDir, 'c.result.json'))).toBe(false);
  });

  it('takes free-cable specs beside harness specs, and refuses via points for them', async () => {
    const b = mkdtempSync(join(tmpdir(), 'dlo-free-'));
    const core = (await loadCore()) as unknown as { synthesize_free(j: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void }; encode_png(w: number, h: number, rgb: Uint8Array): Uint8Array };
    const scene = core.synthesize_free(JSON.stringify({ seed: 27, width: 720, height: 540, n_cables: 3, diameter_px: 10, loops: 1, u_turns: 0.5, from_border: 0 }));
    const desc = JSON.parse(scene.description_json()) as { harness: Record<string, unknown>; truth: unknown };
    writeFileSync(join(b, 'loose.png'), core.encode_png(scene.width, scene.height, scene.rgb()));
    scene.free();
    writeFileSync(join(b, 'loose.harness.json'), JSON.stringify({ ...desc.harness, image: 'loose.png' }));
    writeFileSync(join(b, 'loose.truth.json'), JSON.stringify(desc.truth));
    copyFileSync(join(dir, 'scene.png'), join(b, 'harness.png'));
    writeFileSync(join(b, 'harness.harness.json'), JSON.stringify({ ...spec, image: 'harness.png' }));
    const r = await run(['--batch', b, '--out-dir', join(b, 'out')]);
    expect(r.code).toBe(0);
    expect(r.out.find((l) => l.includes('loose:'))).toMatch(/3 cables: .*correct 3\/3/);
    const res = validateResult(JSON.parse(readFileSync(join(b, 'out', 'loose.result.json'), 'utf8')));
    expect(res.free_cables).toBe(true);
    const via = await run(['--spec', join(b, 'loose.harness.json'), '--image', join(b, 'loose.png'), '--out', join(b, 'v.json'), '--via', 'c1:5,5']);
    expect(via.code).toBe(2);
    expect(via.err[0]).toMatch(/--via: via points are for harness cables/);
    expect(existsSync(join(b, 'v.json'))).toBe(false);
  });

  it('refuses a folder without specs', async () => {
    const r = await run(['--batch', mkdtempSync(join(tmpdir(), 'dlo-empty-'))]);
    expect(r.code).toBe(2);
    expect(r.err[0]).toMatch(/no \*\.harness\.json in/);
  });
});

