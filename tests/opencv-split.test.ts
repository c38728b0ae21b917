// The browser's opencv.js (issue 17): the package's script split at build time into a small
// script and its `.wasm` (engine/opencv-split.ts, vite.config.ts). The split library must
// be the same library: loaded the way the worker loads it, it gives the command line's
// pixels for the same photo.

import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { describe, expect, it } from 'vitest';
import { validateHarnessSpec } from '../web/src/contract/validate.ts';
import { prepareFrame } from '../web/src/engine/cvops.ts';
import { decodePhoto } from '../web/src/engine/driver.ts';
import { loadEngine } from '../web/src/engine/node.ts';
import { splitOpenCv } from '../web/src/engine/opencv-split.ts';
import { loadSplit } from './helpers/opencv.ts';
import { planFrame } from '../web/src/engine/preprocess.ts';

const source = readFileSync(createRequire(import.meta.url).resolve('@techstark/opencv-js/dist/opencv.js'), 'utf8');

describe('opencv.js split for the browser', () => {
  const { script, wasm } = splitOpenCv(source);

  it('leaves a script a tenth of the size and a valid WebAssembly module', () => {
    expect(script.length).toBeLessThan(source.length / 10);
    expect(script).not.toContain('data:application/octet-stream;base64,A');
    expect(WebAssembly.validate(wasm as Uint8Array<ArrayBuffer>)).toBe(true);
  });

  it('loaded as the worker loads it, gives the command line its pixels', async () => {
    const split = await loadSplit(script, wasm);
    const { core, cv } = await loadEngine();
    const spec = validateHarnessSpec(JSON.parse(readFileSync('public/samples/demo.harness.json', 'utf8')));
    const photo = decodePhoto(core, new Uint8Array(readFileSync('public/samples/demo.png')));
    const plan = planFrame(spec, photo.width, photo.height, 4);
    const [a, b] = [prepareFrame(split, photo.rgb, photo.width, photo.height, plan), prepareFrame(cv, photo.rgb, photo.width, photo.height, plan)];
    expect(a.edges.some((v) => v > 0)).toBe(true);
    expect(Buffer.from(a.rgb).equals(Buffer.from(b.rgb))).toBe(true);
    expect(Buffer.from(a.edges).equals(Buffer.from(b.edges))).toBe(true);
    expect(Buffer.from(a.edgeDist.buffer).equals(Buffer.from(b.edgeDist.buffer))).toBe(true);
  }, 60_000);

  it('refuses a script that is not the pinned package, naming it', () => {
    expect(() => splitOpenCv('var cv = {};')).toThrow(/@techstark\/opencv-js/);
    expect(() => splitOpenCv(source + source)).toThrow(/exactly one/);
  });
});
