// Small synthetic scenes rendered by the core, for tests that need a photo with exact truth.

import type { HarnessSpec, TruthFile } from '../../web/src/contract/types.ts';
import { validateHarnessSpec, validateTruth } from '../../web/src/contract/validate.ts';
import type { Photo } from '../../web/src/engine/driver.ts';
import { loadCore } from '../../web/src/engine/node.ts';

interface SynthCore {
  synthesize(json: string): { width: number; height: number; rgb(): Uint8Array; description_json(): string; free(): void };
  encode_png(w: number, h: number, rgb: Uint8Array): Uint8Array;
  encode_jpeg(w: number, h: number, rgb: Uint8Array, q: number): Uint8Array;
}

export interface TestScene {
  photo: Photo;
  spec: HarnessSpec;
  truth: TruthFile;
  png: Uint8Array;
}

export async function renderScene(config: Record<string, unknown>): Promise<TestScene> {
  const core = (await loadCore()) as unknown as SynthCore;
  const scene = core.synthesize(JSON.stringify({ width: 640, height: 480, px_per_mm: 5, n_cables: 5, ...config }));
  const rgb = scene.rgb();
  const desc = JSON.parse(scene.description_json()) as { harness: unknown; truth: unknown };
  const out = {
    photo: { width: scene.width, height: scene.height, rgb, orientation: 1 },
    spec: validateHarnessSpec(desc.harness),
    truth: validateTruth(desc.truth),
    png: core.encode_png(scene.width, scene.height, rgb),
  };
  scene.free();
  return out;
}
