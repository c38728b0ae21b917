// Hostile input is normal input (issue 13): every case a hostile user tried gets a clear
// message naming the field and why, a non-zero exit, and leaves what the user had intact.

import { createHash } from 'node:crypto';
import { mkdirSync, mkdtempSync, readdirSync, readFileSync, symlinkSync, writeFileSync } from 'node:fs';
import { request } from 'node:http';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { fsMessage, insideFolder, terminalLine, writeFileAtomic } from '../web/src/cli/files.ts';
import { serveDirectory } from '../web/src/cli/serve.ts';
import { parseJson, validateHarnessSpec } from '../web/src/contract/validate.ts';
import { errorMessage, estimateHarness, type EngineDeps } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { runCli, writeMutatedSpec } from './helpers/cli.ts';
import { renderScene } from './helpers/scenes.ts';

let dir: string;
let spec: Record<string, any>;
let deps: EngineDeps;
let png: Uint8Array;
let jpeg: Uint8Array;
let width: number;
let height: number;
let rgb: Uint8Array;

const run = runCli;
const writeSpec = (name: string, mutate: (s: any) => void) => writeMutatedSpec(dir, spec, name, mutate);

function crc32(bytes: Uint8Array): number {
  let c = ~0;
  for (const b of bytes) {
    c ^= b;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  return ~c >>> 0;
}

const sha = (path: string) => createHash('sha256').update(readFileSync(path)).digest('hex');
const specPath = () => join(dir, 'scene.harness.json');
const imagePath = () => join(dir, 'scene.png');

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 'dlo-hostile-'));
  deps = await loadEngine();
  const sc = await renderScene({ seed: 5, n_cables: 4, repeated_colors: false, colors: ['red', 'blue', 'green', 'yellow'] });
  ({ png } = sc);
  ({ width, height, rgb } = sc.photo);
  jpeg = (deps.core as unknown as { encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array }).encode_jpeg(width, height, rgb, 90);
  writeFileSync(imagePath(), png);
  writeFileSync(join(dir, 'scene.jpg'), jpeg);
  spec = { ...sc.spec, image: 'scene.png' };
  writeFileSync(specPath(), JSON.stringify(spec));
  writeFileSync(join(dir, 'scene.truth.json'), JSON.stringify(sc.truth));
});

/** Runs the command line and checks the common promise: one `error:` line, non-zero exit, no trace. */
async function refused(args: string[], message: RegExp): Promise<void> {
  const r = await run(args);
  expect(r.code, r.out.join('\n')).not.toBe(0);
  expect(r.err[0]).toMatch(/^error: /);
  expect(r.err.join('\n')).toMatch(message);
  expect(r.err.join('\n')).not.toMatch(/\n\s+at |undefined|Infinity/);
}

describe('the command line never destroys its input', () => {
  it.each([
    ['--out is the photo', () => ['--spec', specPath(), '--image', imagePath(), '--out', imagePath()], /--out .* is the same file as --image/],
    ['--out is the spec', () => ['--spec', specPath(), '--image', imagePath(), '--out', specPath()], /--out .* is the same file as --spec/],
    ['--out is the truth', () => ['--spec', specPath(), '--image', imagePath(), '--out', join(dir, 'scene.truth.json'), '--score', join(dir, 'scene.truth.json')], /same file as --score/],
    ['--overlay is the photo', () => ['--spec', specPath(), '--image', imagePath(), '--out', join(dir, 'o.json'), '--overlay', imagePath()], /--overlay .* is the same file as --image/],
    ['--out reaches the photo through ..', () => ['--spec', specPath(), '--image', imagePath(), '--out', join(dir, 'sub', '..', 'scene.png')], /same file as --image/],
    ['--out and --overlay are one file', () => ['--spec', specPath(), '--image', imagePath(), '--out', join(dir, 'same.out'), '--overlay', join(dir, 'same.out')], /--overlay .* is the same file as --out/],
  ])('%s: refused, every input byte for byte as it was', async (_name, args, message) => {
    const before = [specPath(), imagePath(), join(dir, 'scene.truth.json')].map(sha);
    await refused(args(), message);
    expect([specPath(), imagePath(), join(dir, 'scene.truth.json')].map(sha)).toEqual(before);
  });

  it('--out through a symlink to the photo is refused too', async () => {
    const link = join(dir, 'link.json');
    symlinkSync(imagePath(), link);
    const before = sha(imagePath());
    await refused(['--spec', specPath(), '--image', imagePath(), '--out', link], /same file as --image/);
    expect(sha(imagePath())).toBe(before);
  });

  it('writes through a temporary sibling: no partial file, no temporary file left', async () => {
    const sub = mkdtempSync(join(tmpdir(), 'dlo-atomic-'));
    const out = join(sub, 'r.result.json');
    writeFileSync(out, 'the previous result');
    const r = await run(['--spec', specPath(), '--image', imagePath(), '--out', out, '--no-critique']);
    expect(r.code).toBe(0);
    expect(JSON.parse(readFileSync(out, 'utf8')).version).toBe(1);
    expect(readdirSync(sub)).toEqual(['r.result.json']);
    // A write that fails (its folder cannot be made: a file is in the way) leaves nothing.
    writeFileSync(join(sub, 'file'), 'x');
    expect(() => writeFileAtomic(join(sub, 'file', 'r.json'), 'data')).toThrow(/cannot create the folder .*file: a (file of that name is in the way|part of the path is a file)/);
    expect(readdirSync(sub).sort()).toEqual(['file', 'r.result.json']);
  });

  it('a folder as --out is named as such', async () => {
    await refused(['--spec', specPath(), '--image', imagePath(), '--out', dir], /--out .* is a folder, not a file/);
  });
});

describe('damaged photos are named, never estimated', () => {
  const cut = (bytes: Uint8Array, share: number) => bytes.subarray(0, Math.floor(bytes.length * share));
  it.each([0.1, 0.5, 0.99])('a JPEG cut at %s', async (share) => {
    const p = join(dir, `cut-${share}.jpg`);
    writeFileSync(p, cut(jpeg, share));
    await refused(['--spec', specPath(), '--image', p, '--out', join(dir, 'cut.json')], /cannot decode the image: the JPEG file is truncated/);
  });

  it('a JPEG whose header claims 7000 × 7000', async () => {
    const j = Buffer.from(jpeg);
    const sof = j.indexOf(Buffer.from([0xff, 0xc0]));
    j.writeUInt16BE(7000, sof + 5);
    j.writeUInt16BE(7000, sof + 7);
    const p = join(dir, 'claims.jpg');
    writeFileSync(p, j);
    await refused(['--spec', specPath(), '--image', p, '--out', join(dir, 'claims.json')], /truncated: its header promises 7000×7000 pixels but its picture data ends after \d+ of \d+ rows/);
  });

  it.each([0.5, 0.99])('a PNG cut at %s', async (share) => {
    const p = join(dir, `cut-${share}.png`);
    writeFileSync(p, cut(png, share));
    await refused(['--spec', specPath(), '--image', p, '--out', join(dir, 'cut.json')], /the PNG file is (truncated|corrupt)/);
  });

  it('a PNG claiming 100000 × 100000 gets the megapixel limit, not a memory error', async () => {
    const p = Buffer.from(png);
    p.writeUInt32BE(100_000, 16);
    p.writeUInt32BE(100_000, 20);
    p.writeUInt32BE(crc32(p.subarray(12, 29)), 29); // a valid header: only its size is absurd
    const file = join(dir, 'huge.png');
    writeFileSync(file, p);
    await refused(['--spec', specPath(), '--image', file, '--out', join(dir, 'huge.json')], /100000×100000 = 10000 megapixels; the limit is 50 megapixels/);
  });

  it('a grayscale photo of a colour harness gets a notice', async () => {
    const gray = new Uint8Array(rgb.length);
    for (let i = 0; i < rgb.length; i += 3) gray[i] = gray[i + 1] = gray[i + 2] = Math.round(0.299 * rgb[i]! + 0.587 * rgb[i + 1]! + 0.114 * rgb[i + 2]!);
    const { result } = estimateHarness(deps, { width, height, rgb: gray, orientation: 1 }, validateHarnessSpec(spec), { algorithm: 'bwp', critique: false, pxPerD: 4 });
    expect(result.notices?.join(' ')).toMatch(/almost no colour/);
    const colour = estimateHarness(deps, { width, height, rgb, orientation: 1 }, validateHarnessSpec(spec), { algorithm: 'bwp', critique: false, pxPerD: 4 });
    expect(colour.result.notices?.join(' ') ?? '').not.toMatch(/almost no colour/);
  });

  it('an irregular photo read leniently says so and reports no cable ok', () => {
    const { result } = estimateHarness(deps, { width, height, rgb, orientation: 1, irregularity: 'the JPEG does not follow the standard (test)' }, validateHarnessSpec(spec), { algorithm: 'bwp', critique: false, pxPerD: 4 });
    expect(result.notices?.join(' ')).toMatch(/does not follow the standard .* no cable is reported ok/);
    expect(result.cables.some((c) => c.status === 'ok')).toBe(false);
  });
});

describe('impossible specs and options are refused before any work', () => {
  it.each([
    ['cables a hundredth of a millimetre wide', (s: any) => (s.cable_diameter_mm = 0.01), /cable_diameter_mm: 0\.01 mm is 0\.0\d+ px in this photo .* under the 1 px/],
    ['corners 3 px apart', (s: any) => (s.connector.second_corner = [s.connector.first_corner[0] + 3, s.connector.first_corner[1]]), /cable_diameter_mm: .* px in this photo \(the connector's [\d.]+ mm span 3\.0 px between the corners\)/],
    ['a connector 1e308 mm wide', (s: any) => (s.connector.width_mm = 1e308), /cable_diameter_mm: .* under the 1 px/],
    ['500 cables on a 27 mm connector', (s: any) => ((s.connector.width_mm = 27), (s.cables = Array.from({ length: 500 }, (_, i) => ({ id: `k${i}`, color_rgb: [200, 0, 0] })))), /cables: 500 cables of [\d.]+ mm need [\d.]+ mm side by side, more than the connector's 27 mm/],
    ['D as wide as the connector', (s: any) => (s.cable_diameter_mm = s.connector.width_mm), /cables: 4 cables of [\d.]+ mm need [\d.]+ mm side by side/],
    ['every cable excluded', (s: any) => (s.exclude = s.cables.map((c: any) => c.id)), /exclude: excludes all 4 cables: there is nothing to estimate/],
    // Corners on the photo's left column, top to bottom, exit "right" (the right-hand normal: −x).
    ['cables leaving off the photo', (s: any) => ((s.connector.first_corner = [1, 100]), (s.connector.second_corner = [1, 300]), (s.exit_side = 'right'), s.cables.forEach((c: any) => delete c.start_px)), /exit_side: the cables would leave the connector towards the outside/],
  ])('%s', async (name, mutate, message) => {
    await refused(['--spec', writeSpec(`${name.replace(/\W/g, '_')}.json`, mutate), '--image', imagePath(), '--out', join(dir, 'x.json')], message);
  });

  it.each([
    [['--params', '{"thr1":1e308}'], /--params: thr1: must be a colour distance per channel, 1–255, got 1e\+308/],
    [['--params', '{"thr2":0.5}'], /--params: thr2: must be a ratio/],
    [['--params', '{"bogus":1}'], /--params: bogus: is not a parameter/],
    [['--canny', '1,1e308'], /--canny: needs 0 < low ≤ high ≤ 1443, got 1, 1e\+308/],
    [['--canny', '60,20'], /--canny: needs 0 < low ≤ high/],
    [['--canny', '20'], /--canny must be LOW,HIGH/],
    [['--px-per-d', '-4'], /--px-per-d must be between 2 and 8, got -4/],
    [['--px-per-d', '-0.5'], /--px-per-d must be between 2 and 8, got -0\.5/],
  ])('%j', async (extra, message) => {
    await refused(['--spec', specPath(), '--image', imagePath(), '--out', join(dir, 'x.json'), ...extra], message);
  });

  it('a spec saved with a UTF-8 byte-order mark is read', async () => {
    const p = join(dir, 'bom.harness.json');
    writeFileSync(p, '\uFEFF' + JSON.stringify(spec));
    const r = await run(['--spec', p, '--image', imagePath(), '--out', join(dir, 'bom.json'), '--no-critique']);
    expect(r.err).toEqual([]);
    expect(r.code).toBe(0);
    expect(() => parseJson('\uFEFF{"a":1}', 'x')).not.toThrow();
  });

  it('file-system errors name the path and the reason in words', () => {
    expect(fsMessage({ code: 'ENOSPC' }, 'cannot write', '/x/r.json')).toBe('cannot write /x/r.json: the disk is full');
    expect(fsMessage({ code: 'EISDIR' }, 'cannot read the spec', '/x')).toBe('cannot read the spec /x: it is a folder, not a file');
    expect(fsMessage({ code: 'EEXIST' }, 'cannot create the folder', '/x')).toMatch(/a file of that name is in the way/);
  });

  it('whatever is thrown becomes a sentence', () => {
    expect(errorMessage(7243)).toBe('an internal error in the image library (code 7243)');
    expect(errorMessage('plain')).toBe('plain');
    expect(errorMessage(undefined)).not.toMatch(/^undefined$/);
    expect(errorMessage(new Error(''))).toBe('Error');
    expect(errorMessage({ a: 1 })).toMatch(/unexpected error/);
  });
});

describe('terminal output shows data as text', () => {
  it('ids and labels with newlines and escape sequences cannot forge lines or colour the terminal', async () => {
    const p = writeSpec('forged.json', (s) => {
      s.cables[0].id = 'c1\nerror: forged line';
      s.cables[1].label = '\u001b[31mred\u001b[0m\u202e';
    });
    const r = await run(['--spec', p, '--image', imagePath(), '--out', join(dir, 'forged.result.json'), '--no-critique']);
    expect(r.code).toBe(0);
    const all = [...r.out, ...r.err];
    expect(all.filter((l) => l.startsWith('error:'))).toEqual([]);
    expect(all.join('\n')).not.toMatch(/[\u0000-\u0009\u000b-\u001f\u007f-\u009f\u202e]/);
    expect(all.join('\n')).toContain('c1\\nerror: forged line');
    expect(all.join('\n')).toContain('\\u{1b}[31mred');
  });

  it('terminalLine escapes every control character and keeps the rest', () => {
    expect(terminalLine('a\tb\r\n\u0007\u009b\u2066é€')).toBe('a\\tb\\r\\n\\u{7}\\u{9b}\\u{2066}é€');
  });
});

describe('batch reads only its own folder', () => {
  it('a spec naming an image outside the folder, or one that is missing, fails alone with its name', async () => {
    const root = mkdtempSync(join(tmpdir(), 'dlo-batch-'));
    const b = join(root, 'batch');
    mkdirSync(b);
    writeFileSync(join(root, 'secret.png'), png);
    writeFileSync(join(b, 'a.png'), png);
    writeFileSync(join(b, 'a.harness.json'), JSON.stringify({ ...spec, image: 'a.png' }));
    writeFileSync(join(b, 'b.harness.json'), JSON.stringify({ ...spec, image: '../secret.png' }));
    writeFileSync(join(b, 'c.harness.json'), JSON.stringify({ ...spec, image: join(root, 'secret.png') }));
    writeFileSync(join(b, 'd.harness.json'), JSON.stringify({ ...spec, image: 'declared.jpg' }));
    const r = await run(['--batch', b, '--no-critique']);
    expect(r.out[0]).toMatch(/^\[1\/4\] a: 4 cables/);
    expect(r.out[1]).toMatch(/^\[2\/4\] b: error: image: "\.\.\/secret\.png" is outside the batch folder/);
    expect(r.out[2]).toMatch(/^\[3\/4\] c: error: image: ".*secret\.png" is outside the batch folder/);
    expect(r.out[3]).toMatch(/^\[4\/4\] d: error: image not found: .*declared\.jpg \(named by the spec's image field\)/);
    expect(r.code).toBe(1);
  });

  it('containment is by path segments, not by prefix', () => {
    const root = mkdtempSync(join(tmpdir(), 'dlo-seg-'));
    expect(insideFolder(join(root, 'dist'), join(root, 'dist-secret', 'x'))).toBe(false);
    expect(insideFolder(join(root, 'dist'), join(root, 'dist', '..foo'))).toBe(true);
    expect(insideFolder(join(root, 'dist'), join(root, 'dist'))).toBe(false);
    expect(insideFolder(join(root, 'dist'), join(root, 'dist'), true)).toBe(true);
  });
});

describe('the static server', () => {
  function get(url: string, path: string): Promise<{ status: number; headers: Record<string, string | string[] | undefined>; body: string }> {
    return new Promise((resolve, reject) => {
      const u = new URL(url);
      const req = request({ host: u.hostname, port: u.port, path, method: 'GET' }, (res) => {
        let body = '';
        res.on('data', (c) => (body += c));
        res.on('end', () => resolve({ status: res.statusCode ?? 0, headers: res.headers, body }));
      });
      req.on('error', reject);
      req.end();
    });
  }

  it('serves only its folder, lists no folder, and sends the security headers', async () => {
    const root = mkdtempSync(join(tmpdir(), 'dlo-serve-'));
    mkdirSync(join(root, 'dist', 'assets'), { recursive: true });
    mkdirSync(join(root, 'dist-secret'));
    mkdirSync(join(root, 'dist', 'empty'));
    writeFileSync(join(root, 'dist', 'index.html'), '<!doctype html><title>app</title>');
    writeFileSync(join(root, 'dist', 'assets', 'worker-abc123.js'), 'self.x = 1;');
    writeFileSync(join(root, 'dist-secret', 'x'), 'secret');
    const s = await serveDirectory(join(root, 'dist'));
    try {
      for (const p of ['/..%2fdist-secret/x', '/../dist-secret/x', '/%2e%2e/dist-secret/x', '/..%5cdist-secret/x']) {
        const r = await get(s.url, p);
        expect(r.status, p).not.toBe(200);
        expect(r.body).not.toContain('secret');
      }
      expect((await get(s.url, '/empty/')).status).toBe(404);
      const page = await get(s.url, '/');
      expect(page.status).toBe(200);
      expect(page.headers['content-security-policy']).toMatch(/default-src 'self'; script-src 'self' 'wasm-unsafe-eval';.*object-src 'none'; base-uri 'none'/);
      expect(page.headers['content-security-policy']).not.toMatch(/unsafe-eval'[^;]*'unsafe-eval|'unsafe-inline'|script-src[^;]*'unsafe-eval'/);
      expect(page.headers['x-content-type-options']).toBe('nosniff');
      const worker = await get(s.url, '/assets/worker-abc123.js');
      expect(worker.headers['content-security-policy']).toMatch(/script-src 'self' 'wasm-unsafe-eval' 'unsafe-eval'/);
    } finally {
      await s.close();
    }
  });
});
