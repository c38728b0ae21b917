// Property tests over hostile specs, photos and command lines (fast-check), through the
// entry points the command line and the worker use: parseJson → validateHarnessSpec →
// estimateHarness, decodePhoto, and the CLI's main(). A bounded number of cases per CI
// run; on failure fast-check prints the seed and path that reproduce it (FC_SEED=… reruns
// with that seed). Properties: nothing throws anything but an Error with a message that
// is a sentence; whatever is accepted gives a contract-valid result; no input changes.

import { createHash } from 'node:crypto';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { main } from '../web/src/cli/estimate.ts';
import { ContractError, parseJson, validateHarnessSpec, validateResult } from '../web/src/contract/validate.ts';
import { decodePhoto, estimateHarness, type EngineDeps, type Photo } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { renderScene } from './helpers/scenes.ts';

const seed = process.env.FC_SEED ? Number(process.env.FC_SEED) : undefined;
const runs = (n: number) => ({ numRuns: Number(process.env.FC_RUNS ?? n), ...(seed !== undefined ? { seed } : {}) });

let deps: EngineDeps;
let photo: Photo;
let spec: Record<string, any>;
let png: Uint8Array;
let jpeg: Uint8Array;

beforeAll(async () => {
  deps = await loadEngine();
  const sc = await renderScene({ seed: 9, n_cables: 3, width: 320, height: 240, px_per_mm: 4, repeated_colors: false, colors: ['red', 'blue', 'green'] });
  photo = sc.photo;
  spec = sc.spec as unknown as Record<string, any>;
  png = sc.png;
  jpeg = (deps.core as unknown as { encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array }).encode_jpeg(photo.width, photo.height, photo.rgb, 85);
});

/** A thrown value is a sentence: an Error whose message is not empty, "undefined" or a dump. */
function expectSentence(e: unknown): void {
  expect(e).toBeInstanceOf(Error);
  const m = (e as Error).message;
  expect(m.length).toBeGreaterThan(3);
  expect(m).not.toMatch(/^undefined$|\bundefined\b.*\bundefined\b|\n\s+at /);
}

const hostileValue = fc.oneof(
  fc.constantFrom(-1, 0, 1e-9, 1e308, -1e308, 2 ** 53, 0.5, 255, 256, 7000),
  fc.integer({ min: 0, max: 400 }),
  fc.double({ noNaN: false }),
  fc.string({ maxLength: 12 }),
  fc.constantFrom('', '<img src=x onerror=alert(1)>', '\u001b[31m', '../../etc/passwd', 'left', 'right', '\uFEFF'),
  fc.constantFrom(null, true, [], {}, [1], [1, 2], [1, 2, 3], [[0, 0]], { id: 'x' }),
);

/** Paths into a harness spec that a mutation may set or delete. */
const field = fc.constantFrom(
  ['version'],
  ['connector'],
  ['connector', 'first_corner'],
  ['connector', 'first_corner', 0],
  ['connector', 'second_corner', 1],
  ['connector', 'width_mm'],
  ['cable_diameter_mm'],
  ['exit_side'],
  ['image'],
  ['exclude'],
  ['cables'],
  ['cables', 0],
  ['cables', 0, 'id'],
  ['cables', 1, 'color_rgb'],
  ['cables', 1, 'color_rgb', 2],
  ['cables', 2, 'start_px'],
  ['cables', 2, 'offset_mm'],
  ['cables', 0, 'length_mm'],
  ['cables', 1, 'label'],
) as fc.Arbitrary<(string | number)[]>;

const mutation = fc.record({ path: field, value: hostileValue, remove: fc.boolean() });

function applyMutation(target: any, m: { path: (string | number)[]; value: unknown; remove: boolean }): void {
  let at = target;
  for (const k of m.path.slice(0, -1)) {
    if (at === null || typeof at !== 'object') return;
    at = at[k];
  }
  if (at === null || typeof at !== 'object') return;
  const last = m.path.at(-1)!;
  if (m.remove) delete at[last];
  else at[last] = m.value;
}

/** Outcome counts per property, printed after each (what the cases reached). */
function tally() {
  const counts: Record<string, number> = {};
  return { add: (k: string) => void (counts[k] = (counts[k] ?? 0) + 1), print: (what: string) => console.log(`fuzz ${what}: ${JSON.stringify(counts)}`) };
}

describe('fuzzing the engine entry points', () => {
  it('mutated specs are refused with a field and a reason, or estimated into a valid result', () => {
    const t = tally();
    fc.assert(
      fc.property(fc.array(mutation, { minLength: 0, maxLength: 3 }), fc.constantFrom('bwp', 'fwp'), fc.boolean(), (mutations, algorithm, bom) => {
        const s = structuredClone(spec);
        for (const m of mutations) applyMutation(s, m);
        const text = (bom ? '\uFEFF' : '') + JSON.stringify(s);
        let parsed;
        try {
          parsed = validateHarnessSpec(parseJson(text, 'fuzzed.harness.json'));
        } catch (e) {
          expect(e).toBeInstanceOf(ContractError);
          expect((e as ContractError).field.length).toBeGreaterThan(0);
          expectSentence(e);
          t.add('refused by validation');
          return;
        }
        try {
          const { result } = estimateHarness(deps, photo, parsed, { algorithm, critique: false, pxPerD: 3 });
          validateResult(JSON.parse(JSON.stringify(result)));
          expect(result.cables.length).toBe(parsed.cables.length - new Set(parsed.exclude ?? []).size);
          t.add('estimated');
        } catch (e) {
          expectSentence(e);
          t.add('refused by the engine');
        }
      }),
      runs(40),
    );
    t.print('specs');
  });

  it('mutated and cut photos are refused with a sentence or decode to a consistent picture; cut ones never decode', () => {
    const t = tally();
    fc.assert(
      fc.property(
        fc.constantFrom('png', 'jpeg'),
        fc.array(fc.tuple(fc.double({ min: 0, max: 1, noNaN: true, maxExcluded: true }), fc.integer({ min: 1, max: 255 })), { maxLength: 4 }),
        fc.option(fc.double({ min: 0, max: 0.995, noNaN: true })),
        (kind, flips, cut) => {
          const seedBytes = kind === 'png' ? png : jpeg;
          let bytes = seedBytes.slice();
          for (const [at, xor] of flips) bytes[Math.floor(at * bytes.length)]! ^= xor;
          if (cut !== null) bytes = bytes.subarray(0, Math.floor(cut * bytes.length));
          try {
            const p = decodePhoto(deps.core, bytes);
            expect(p.rgb.length).toBe(p.width * p.height * 3);
            // Cut before its last chunk (PNG's IEND is 12 bytes, JPEG's EOI 2): must not decode.
            if (flips.length === 0 && cut !== null) expect(bytes.length).toBeGreaterThanOrEqual(seedBytes.length - (kind === 'png' ? 12 : 2));
            t.add('decoded');
          } catch (e) {
            expectSentence(e);
            expect((e as Error).message).toMatch(/^cannot decode the image: /);
            t.add('refused');
          }
        },
      ),
      runs(300),
    );
    t.print('photos');
  });
});

describe('fuzzing the command line', () => {
  it('random command lines: one error line or a result, never an input changed', async () => {
    const t = tally();
    const dir = mkdtempSync(join(tmpdir(), 'dlo-fuzz-cli-'));
    const files = { spec: join(dir, 's.harness.json'), image: join(dir, 's.png'), truth: join(dir, 's.truth.json') };
    writeFileSync(files.spec, JSON.stringify(spec));
    writeFileSync(files.image, png);
    writeFileSync(files.truth, JSON.stringify({ version: 1, cables: [] }));
    const originals = new Map(Object.values(files).map((f) => [f, readFileSync(f)]));
    const hash = (f: string) => createHash('sha256').update(readFileSync(f)).digest('hex');
    const before = new Map([...originals.keys()].map((f) => [f, hash(f)]));
    const valueFlag = fc.constantFrom('--spec', '--image', '--out', '--overlay', '--score', '--px-per-d', '--canny', '--params', '--algorithm', '--without', '--batch', '--out-dir');
    const switchFlag = fc.constantFrom('--no-critique', '--critique', '--paper', '--enhanced', '--bogus', '-h');
    const value = fc.constantFrom(files.spec, files.image, files.truth, dir, join(dir, 'out.json'), join(dir, 'o.png'), '-4', '0', '3', '1e308', 'NaN', 'fwp', 'cnn', '{"thr1":1e308}', '{"thr1":70}', '{"thr9":1}', '20,60', '1,1e308', '', '\u001b[2J', 'x\nerror: forged', 'local_fit,nope');
    // Options as a user types them: a flag with its value, or a switch; half the cases start
    // from a valid command, so the options reach the engine.
    const option = fc.oneof(fc.tuple(valueFlag, value), fc.tuple(switchFlag), fc.tuple(value));
    await fc.assert(
      fc.asyncProperty(fc.boolean(), fc.array(option, { maxLength: 4 }), async (valid, options) => {
        const argv = [...(valid ? ['--spec', files.spec, '--image', files.image, '--out', join(dir, 'out.json')] : []), ...options.flat()];
        for (const [f, bytes] of originals) writeFileSync(f, bytes);
        // The files this command line reads; an output may replace any other file.
        const inputs = argv.flatMap((a, i) => (['--spec', '--image', '--score'].includes(a) && originals.has(argv[i + 1]!) ? [argv[i + 1]!] : []));
        const out: string[] = [];
        const err: string[] = [];
        // Relative outputs (`--out cnn`) land in the temporary folder, not in the checkout.
        const cwd = process.cwd();
        process.chdir(dir);
        let code: number;
        try {
          code = await main(['--no-critique', ...argv], (s) => out.push(s), (s) => err.push(s));
        } finally {
          process.chdir(cwd);
        }
        expect(Number.isInteger(code)).toBe(true);
        t.add(`exit ${code}`);
        for (const line of [...out, ...err]) expect(line).not.toMatch(/[\u0000-\u0009\u000b-\u001f]/);
        if (code !== 0 && err.length) expect(err[0]).toMatch(/^error: /);
        expect(err.join('\n')).not.toMatch(/\n\s+at |error: undefined/);
        for (const f of inputs) expect(hash(f), `${f} was an input of ${JSON.stringify(argv)}`).toBe(before.get(f));
      }),
      runs(60),
    );
    t.print('command lines');
  });
});
