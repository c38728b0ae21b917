// opencv.js as the browser loads it (issue 17): the package ships one 10.9 MB script with
// its WebAssembly inside as base64, so every visit parses the text, decodes it and compiles
// the module again, blocking the worker meanwhile. Split at build time into a small script
// and a separate `.wasm`, the module is fetched and compiled by streaming, off the worker's
// thread, and the browser caches the compiled code across visits. The script and the
// module are the package's own bytes; nothing of the library changes.

/** The global through which the worker hands opencv.js its `Module` (emscripten's
 *  `instantiateWasm` hook): the package's UMD wrapper always starts from an empty one. */
export const MODULE_GLOBAL = 'dloOpenCvModule';

/** The `Module` to set as `MODULE_GLOBAL` before the split script runs: it hands opencv.js
 *  the module compiled already (emscripten's `instantiateWasm` hook). */
export function moduleSupplying(module: WebAssembly.Module): { instantiateWasm: (imports: WebAssembly.Imports, receive: (instance: WebAssembly.Instance, module: WebAssembly.Module) => void) => object } {
  return {
    instantiateWasm(imports, receive) {
      void WebAssembly.instantiate(module, imports).then((instance) => receive(instance, module));
      return {};
    },
  };
}

const WASM_START = 'wasmBinaryFile="data:application/octet-stream;base64,';
const MODULE_CALL = 'return cv(Module);';

function onlyOnce(source: string, what: string): number {
  const at = source.indexOf(what);
  if (at < 0 || source.indexOf(what, at + 1) >= 0) throw new Error(`opencv.js: expected exactly one \`${what.slice(0, 40)}\` (is @techstark/opencv-js the pinned version?)`);
  return at;
}

/** The script without its embedded module, taking its `Module` from `MODULE_GLOBAL` when set,
 *  and the module's bytes. */
export function splitOpenCv(source: string): { script: string; wasm: Uint8Array } {
  const start = onlyOnce(source, WASM_START) + WASM_START.length;
  const end = source.indexOf('"', start);
  const wasm = Uint8Array.from(Buffer.from(source.slice(start, end), 'base64'));
  if (!(wasm[0] === 0 && wasm[1] === 0x61 && wasm[2] === 0x73 && wasm[3] === 0x6d)) throw new Error('opencv.js: the embedded module is not WebAssembly');
  // The file name is never fetched: `instantiateWasm` supplies the module.
  let script = `${source.slice(0, start - WASM_START.length)}wasmBinaryFile="opencv-module-supplied-by-instantiateWasm.wasm"${source.slice(end + 1)}`;
  onlyOnce(script, MODULE_CALL);
  script = script.replace(MODULE_CALL, `return cv(typeof globalThis.${MODULE_GLOBAL} === 'object' ? globalThis.${MODULE_GLOBAL} : Module);`);
  return { script, wasm };
}
