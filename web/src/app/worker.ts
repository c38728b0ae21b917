/// <reference lib="webworker" />
// The engine worker: loads the same WASM core and the same opencv.js as the command line
// (both served by the site itself), decodes photos and runs the engine driver off the
// page's thread. Cancelling terminates the worker; the page starts a fresh one.

import { ContractError } from '../contract/validate.ts';
import { decodePhoto, errorMessage, estimateSpec, type CoreModule, type EngineDeps, type EngineKept, type Photo } from '../engine/driver.ts';
import type { OpenCv, PreparedFrames } from '../engine/cvops.ts';
import { trackFrame } from '../engine/live.ts';
import type { FromWorker, ToWorker } from './protocol.ts';
import init, * as glue from '../wasm/pkg/dlo_core.js';
import wasmUrl from '../wasm/pkg/dlo_core_bg.wasm?url';
import { scriptUrl as opencvScriptUrl, wasmUrl as opencvWasmUrl } from 'virtual:opencv';
import { MODULE_GLOBAL, moduleSupplying } from '../engine/opencv-split.ts';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = (m: FromWorker, transfer: Transferable[] = []) => scope.postMessage(m, transfer);

/** opencv.js is a UMD script: evaluated in the worker's global scope it defines `cv`,
 *  which becomes usable once its runtime has initialised. Its module, split from it at build
 *  time (opencv-split.ts), is compiled by streaming while the script downloads, and handed
 *  over through emscripten's `instantiateWasm`. */
async function loadOpenCv(): Promise<OpenCv> {
  const compiled = WebAssembly.compileStreaming(fetch(opencvWasmUrl));
  const source = await (await fetch(opencvScriptUrl)).text();
  const module = await compiled;
  (scope as unknown as Record<string, unknown>)[MODULE_GLOBAL] = moduleSupplying(module);
  (0, eval)(source);
  const g = scope as unknown as { cv?: OpenCv & { then?: unknown; onRuntimeInitialized?: () => void; Mat?: unknown } };
  let mod = g.cv;
  if (!mod) throw new Error('opencv.js did not define cv');
  if (mod instanceof Promise) mod = (await mod) as typeof mod;
  const cv = mod!;
  if (!cv.Mat) await new Promise<void>((resolve) => (cv.onRuntimeInitialized = () => resolve()));
  if (typeof cv.then === 'function') delete cv.then;
  return cv;
}

// Both start when the worker does; a photo is decoded as soon as the core is there, without
// waiting for opencv.js, which only estimation needs.
const core: Promise<CoreModule> = init({ module_or_path: wasmUrl }).then(() => glue as unknown as CoreModule);
const deps: Promise<EngineDeps> = Promise.all([core, loadOpenCv()]).then(([core, cv]) => ({ core, cv }));

let photo: Photo | null = null;
/** The frames prepared for `photo`, so that Run again on it skips opencv.js's work. */
let prepared: PreparedFrames = new Map();
/** The last estimate's engine on `photo`: Run again on it takes over its memo of colour
 *  evidence, masks and BWP lines when the settings fill it alike (`EngineKept`). */
let kept: EngineKept = {};

/** A new photo: nothing prepared for the last one serves it. */
function forgetPhoto(): void {
  prepared = new Map();
  kept.engine?.free();
  kept = {};
}

deps.then(
  () => post({ type: 'ready' }),
  (e) => post({ type: 'error', job: -1, message: `the engine could not start: ${errorMessage(e)}` }),
);

scope.onmessage = async (ev: MessageEvent<ToWorker>) => {
  const msg = ev.data;
  try {
    if (msg.type === 'decode') {
      // A photo that fails to decode throws here: the previous one stays loaded.
      photo = decodePhoto(await core, msg.bytes);
      forgetPhoto();
      const rgba = toRgba(photo);
      post({ type: 'decoded', job: msg.job, width: photo.width, height: photo.height, orientation: photo.orientation, rgba }, [rgba.buffer]);
    } else if (msg.type === 'adopt') {
      await core;
      forgetPhoto();
      photo = { width: msg.width, height: msg.height, orientation: msg.orientation, rgb: glue.rgba_to_rgb(new Uint8Array(msg.rgba.buffer, msg.rgba.byteOffset, msg.rgba.byteLength)) };
      post({ type: 'adopted', job: msg.job });
    } else if (msg.type === 'estimate') {
      const engine = await deps;
      if (!photo) throw new Error('no photo is loaded');
      const total = msg.spec.cables.length - new Set(msg.spec.exclude ?? []).size;
      const output = estimateSpec(engine, photo, msg.spec, {
        ...msg.options,
        prepared,
        kept,
        onProgress: (p) => post({ type: 'progress', job: msg.job, ...p }),
        onIteration: (p) => post({ type: 'iteration', job: msg.job, total, ...p }),
      });
      post({ type: 'result', job: msg.job, output }, output.debug ? [output.debug.edges.buffer as ArrayBuffer] : []);
    } else if (msg.type === 'track') {
      const engine = await deps;
      const frame: Photo = { width: msg.width, height: msg.height, orientation: 1, rgb: engine.core.rgba_to_rgb(new Uint8Array(msg.rgba.buffer, msg.rgba.byteOffset, msg.rgba.byteLength)) };
      const previous = msg.previous ? new Map(msg.previous.map((c) => [c.id, c])) : null;
      const { output, lost, connector, starts, bench, spec } = trackFrame(engine, frame, msg.spec, { ...msg.options, debug: false }, previous, msg.connector, msg.starts, msg.bench);
      // The frame the operator freezes is the one estimated last.
      photo = frame;
      forgetPhoto();
      post({ type: 'tracked', job: msg.job, output, lost, connector, starts, bench, spec });
    }
  } catch (e) {
    post({ type: 'error', job: msg.job, message: errorMessage(e), ...(e instanceof ContractError ? { field: e.field } : {}) });
  }
};

function toRgba(p: Photo): Uint8ClampedArray<ArrayBuffer> {
  const rgba = glue.rgb_to_rgba(p.rgb);
  return new Uint8ClampedArray(rgba.buffer as ArrayBuffer, rgba.byteOffset, rgba.byteLength);
}
