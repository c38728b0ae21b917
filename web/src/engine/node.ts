// Loading the engine in Node (command line, tests, benchmarks): the browser's engine (its
// build here adds the synthetic scene generator) and the same opencv.js, from local files.

import { existsSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import type { OpenCv } from './cvops.ts';
import type { CoreModule, EngineDeps } from './driver.ts';

const here = fileURLToPath(new URL('.', import.meta.url));

let cached: Promise<EngineDeps> | undefined;

/** opencv.js is a thenable that resolves once `onRuntimeInitialized` has fired; it is
 *  wrapped so that awaiting it does not recurse into its own `then`. */
export function loadOpenCv(): Promise<OpenCv> {
  const require = createRequire(import.meta.url);
  // opencv.js installs process-wide handlers that rethrow (and print its whole source);
  // the command line reports its own errors, so they are removed again.
  const before = { u: process.listeners('uncaughtException'), r: process.listeners('unhandledRejection') };
  const mod = require('@techstark/opencv-js') as OpenCv & { then?: (cb: (cv: OpenCv) => void) => void; onRuntimeInitialized?: () => void };
  return new Promise((resolve) => {
    const done = (cv: OpenCv) => {
      for (const l of process.listeners('uncaughtException')) if (!before.u.includes(l)) process.removeListener('uncaughtException', l);
      for (const l of process.listeners('unhandledRejection')) if (!before.r.includes(l)) process.removeListener('unhandledRejection', l);
      const ready = cv as OpenCv & { then?: unknown };
      delete ready.then;
      resolve(ready);
    };
    if (typeof mod.then === 'function') mod.then(done);
    else if ((mod as unknown as { Mat?: unknown }).Mat) done(mod);
    else mod.onRuntimeInitialized = () => done(mod);
  });
}

/** The command line's WASM build (the browser's engine plus the synthetic scene
 *  generator), from the sources (web/src/engine/) or from the bundle (build/cli/). */
function toolsPackage(): string {
  for (const dir of [`${here}../wasm/pkg-tools/`, `${here}../../web/src/wasm/pkg-tools/`]) if (existsSync(`${dir}dlo_core_bg.wasm`)) return dir;
  throw new Error('the WASM core is not built: run `npm run setup` first');
}

export async function loadCore(): Promise<CoreModule> {
  const pkg = toolsPackage();
  let bytes: Buffer;
  try {
    bytes = readFileSync(`${pkg}dlo_core_bg.wasm`);
  } catch {
    throw new Error('the WASM core is not built: run `npm run setup` first');
  }
  const glue = (await import(/* @vite-ignore */ `${pkg}dlo_core.js`)) as CoreModule & { initSync(o: { module: BufferSource }): unknown };
  glue.initSync({ module: new Uint8Array(bytes) });
  return glue;
}

/** The engine's dependencies, loaded once per process. */
export function loadEngine(): Promise<EngineDeps> {
  cached ??= Promise.all([loadCore(), loadOpenCv()]).then(([core, cv]) => ({ core, cv }));
  return cached;
}
