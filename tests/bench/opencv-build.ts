// Would a build of opencv.js with only the functions the engine calls load faster (issue 17,
// item 1)? A benchmark, not a test: it compares such a build (`bash scripts/build-opencv-min.sh`)
// with the pinned package, both split as the app splits opencv.js (engine/opencv-split.ts):
// the bytes the browser downloads, the module's compile and the library's start in Node
// (alternating, medians), and whether it gives the package's pixels on the bundled demo and
// the shared real photos (resize, rotation, Canny, distance map).
//   npm run bench:opencv -- --custom bench-out/opencv-min/opencv.js [--runs 9]

import { existsSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { gzipSync } from 'node:zlib';
import { validateHarnessSpec } from '../../web/src/contract/validate.ts';
import { prepareFrame } from '../../web/src/engine/cvops.ts';
import { decodePhoto } from '../../web/src/engine/driver.ts';
import { loadCore } from '../../web/src/engine/node.ts';
import { splitOpenCv } from '../../web/src/engine/opencv-split.ts';
import { planFrame } from '../../web/src/engine/preprocess.ts';
import { loadSplit } from '../helpers/opencv.ts';

const { values } = parseArgs({ options: { custom: { type: 'string' }, runs: { type: 'string' } } });
if (!values.custom) throw new Error('--custom: the opencv.js to compare (bash scripts/build-opencv-min.sh writes bench-out/opencv-min/opencv.js)');
const runs = Number(values.runs ?? 9);
const root = join(import.meta.dirname, '..', '..');
const builds = [
  { name: '@techstark/opencv-js (pinned)', ...splitOpenCv(readFileSync(createRequire(import.meta.url).resolve('@techstark/opencv-js/dist/opencv.js'), 'utf8')) },
  { name: values.custom, ...splitOpenCv(readFileSync(values.custom, 'utf8')) },
];
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;
const kb = (n: number) => `${(n / 1024).toFixed(0)} KB`;

console.log('what the browser downloads (raw, gzip -6):');
for (const b of builds) console.log(`  ${b.name}: script ${kb(b.script.length)} (${kb(gzipSync(b.script).length)}), module ${kb(b.wasm.length)} (${kb(gzipSync(b.wasm).length)})`);

const compile: number[][] = builds.map(() => []);
const start: number[][] = builds.map(() => []);
for (let i = 0; i <= runs; i++)
  for (const [k, b] of builds.entries()) {
    let t = performance.now();
    await WebAssembly.compile(b.wasm as Uint8Array<ArrayBuffer>);
    const c = performance.now() - t;
    t = performance.now();
    await loadSplit(b.script, b.wasm);
    if (i > 0) (compile[k]!.push(c), start[k]!.push(performance.now() - t)); // the first round warms up
  }
console.log(`\nin Node ${process.version}, medians of ${runs} alternating runs:`);
for (const [k, b] of builds.entries()) console.log(`  ${b.name}: compile ${median(compile[k]!).toFixed(0)} ms, compile + start ${median(start[k]!).toFixed(0)} ms`);

const core = await loadCore();
const [pinned, custom] = await Promise.all(builds.map((b) => loadSplit(b.script, b.wasm)));
const real = join(root, '..', 'shared', 'data', 'real');
const photos = [{ spec: join(root, 'public/samples/demo.harness.json'), image: join(root, 'public/samples/demo.png') }];
for (const n of ['wh1_pinkblue', 'wh1_multicolor']) if (existsSync(join(real, `${n}.jpeg`))) photos.push({ spec: join(real, `${n}.harness.json`), image: join(real, `${n}.jpeg`) });
console.log('\nthe same pixels as the pinned package (4 px/D), and the time of the per-photo operations (median of the runs, alternating):');
for (const p of photos) {
  const spec = validateHarnessSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
  const photo = decodePhoto(core, new Uint8Array(readFileSync(p.image)));
  const plan = planFrame(spec, photo.width, photo.height, 4);
  const [a, b] = [pinned!, custom!].map((cv) => prepareFrame(cv, photo.rgb, photo.width, photo.height, plan));
  const same = (x: ArrayBufferView, y: ArrayBufferView) => Buffer.from(x.buffer, x.byteOffset, x.byteLength).equals(Buffer.from(y.buffer, y.byteOffset, y.byteLength));
  const ms: number[][] = [[], []];
  for (let i = 0; i < runs; i++)
    for (const [k, cv] of [pinned!, custom!].entries()) {
      const t = performance.now();
      prepareFrame(cv, photo.rgb, photo.width, photo.height, plan);
      ms[k]!.push(performance.now() - t);
    }
  console.log(`  ${p.image.split('/').pop()}: frame ${same(a!.rgb, b!.rgb)}, edges ${same(a!.edges, b!.edges)}, distance map ${same(a!.edgeDist, b!.edgeDist)}, photo mask ${same(a!.valid, b!.valid)}; ${median(ms[0]!).toFixed(1)} ms against ${median(ms[1]!).toFixed(1)} ms`);
}
