// opencv.js loaded the way the app's worker loads it (engine/opencv-split.ts), for tests and
// benchmarks in Node.

import { runInNewContext } from 'node:vm';
import type { OpenCv } from '../../web/src/engine/cvops.ts';
import { MODULE_GLOBAL, moduleSupplying } from '../../web/src/engine/opencv-split.ts';

/** Evaluates the split script as the worker does: in a global scope of its own, its module
 *  handed over through `instantiateWasm`. */
export async function loadSplit(script: string, wasm: Uint8Array): Promise<OpenCv> {
  const module = await WebAssembly.compile(wasm as Uint8Array<ArrayBuffer>);
  const scope: Record<string, unknown> = { WebAssembly, console, performance, setTimeout, clearTimeout, TextDecoder, TextEncoder };
  scope[MODULE_GLOBAL] = moduleSupplying(module);
  runInNewContext(script, scope);
  type Loading = OpenCv & { Mat?: unknown; onRuntimeInitialized?: () => void; then?: (ready: (m?: Loading) => void) => void };
  const cv = scope.cv as Loading;
  if (cv.Mat) {
    delete cv.then;
    return cv as OpenCv;
  }
  // The package's `cv` is the library, initialised later; a build by another emscripten
  // (scripts/build-opencv-min.sh) gives a promise of it instead.
  return new Promise<OpenCv>((resolve) => {
    const done = (m: Loading) => {
      delete m.then; // resolving with a thenable would wait on it again
      resolve(m);
    };
    if (typeof cv.then === 'function' && !('onRuntimeInitialized' in cv)) cv.then((m) => done(m ?? cv));
    else cv.onRuntimeInitialized = () => done(cv);
  });
}
