// Synthetic harness photos with exact ground truth, rendered by the WASM core.
//   npm run synth -- --out DIR [--seed N] [--config '{"background":"marbled",...}'] [--name NAME] [--jpeg Q] [--free]
// --free renders loose cables with no connector (a free-cable spec, issue 16).
// Writes NAME.png (or .jpg), NAME.harness.json and NAME.truth.json per the contract.

import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { loadCore } from '../engine/node.ts';
import { reportWritten, runWhenScript } from './files.ts';

export interface SceneFiles {
  name: string;
  image: string;
  harness: string;
  truth: string;
}

interface RenderedScene {
  width: number;
  height: number;
  rgb(): Uint8Array;
  description_json(): string;
  free(): void;
}

interface SynthCore {
  synthesize(json: string): RenderedScene;
  synthesize_free(json: string): RenderedScene;
  encode_png(w: number, h: number, rgb: Uint8Array): Uint8Array;
  encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array;
}

/** Renders one scene into `dir`; `jpeg` gives a JPEG of that quality instead of a PNG;
 *  `kind` 'free' a free-cable scene (no connector). */
export async function writeScene(dir: string, name: string, config: Record<string, unknown>, jpeg?: number, kind: 'harness' | 'free' = 'harness'): Promise<SceneFiles> {
  const core = (await loadCore()) as unknown as SynthCore;
  const scene = kind === 'free' ? core.synthesize_free(JSON.stringify(config)) : core.synthesize(JSON.stringify(config));
  const rgb = scene.rgb();
  const desc = JSON.parse(scene.description_json()) as { harness: Record<string, unknown>; truth: Record<string, unknown> };
  const file = jpeg ? `${name}.jpg` : `${name}.png`;
  const bytes = jpeg ? core.encode_jpeg(scene.width, scene.height, rgb, jpeg) : core.encode_png(scene.width, scene.height, rgb);
  scene.free();
  desc.harness.image = file;
  desc.truth.image = file;
  mkdirSync(dir, { recursive: true });
  const files = { name, image: join(dir, file), harness: join(dir, `${name}.harness.json`), truth: join(dir, `${name}.truth.json`) };
  writeFileSync(files.image, bytes);
  writeFileSync(files.harness, JSON.stringify(desc.harness, null, 1) + '\n');
  writeFileSync(files.truth, JSON.stringify(desc.truth) + '\n');
  return files;
}

async function main(argv: string[]): Promise<number> {
  const { values } = parseArgs({
    args: argv,
    options: { out: { type: 'string' }, seed: { type: 'string' }, config: { type: 'string' }, name: { type: 'string' }, jpeg: { type: 'string' }, free: { type: 'boolean' } },
  });
  if (!values.out) {
    console.error('error: --out DIR is required');
    return 2;
  }
  let config: Record<string, unknown> = {};
  if (values.config) {
    try {
      config = JSON.parse(values.config) as Record<string, unknown>;
    } catch (e) {
      console.error(`error: --config is not JSON: ${(e as Error).message}`);
      return 2;
    }
  }
  const seed = Number(values.seed ?? config.seed ?? 1);
  const name = values.name ?? `${values.free ? 'free' : 'synthetic'}-${seed}`;
  const out = values.out;
  return reportWritten(async () => {
    const f = await writeScene(out, name, { ...config, seed }, values.jpeg ? Number(values.jpeg) : undefined, values.free ? 'free' : 'harness');
    return [f.image, f.harness, f.truth];
  });
}

runWhenScript(import.meta.url, main);
