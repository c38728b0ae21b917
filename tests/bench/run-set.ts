// Shared by the benchmark and the regression test: render a scene set into a folder
// (cached: a scene is rendered once per folder) and estimate + score each scene.

import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { writeScene } from '../../web/src/cli/synth.ts';
import { scoreResult, type ImageScore } from '../../web/src/contract/scoring.ts';
import type { HarnessSpec, ResultFile, TruthFile } from '../../web/src/contract/types.ts';
import { validateHarnessSpec, validateTruth } from '../../web/src/contract/validate.ts';
import { decodePhoto, estimateHarness, type EngineDeps, type EstimateOptions, type Photo } from '../../web/src/engine/driver.ts';
import { mmPerPx } from '../../web/src/engine/preprocess.ts';
import type { SceneSpec } from './set.ts';

export interface LoadedScene {
  spec: SceneSpec;
  harness: HarnessSpec;
  truth: TruthFile;
  photo: Photo;
  imagePath: string;
}

export async function loadScene(deps: EngineDeps, dir: string, s: SceneSpec): Promise<LoadedScene> {
  const harnessPath = join(dir, `${s.name}.harness.json`);
  const imagePath = join(dir, `${s.name}.${s.jpeg ? 'jpg' : 'png'}`);
  if (!existsSync(harnessPath) || !existsSync(imagePath)) await writeScene(dir, s.name, s.config, s.jpeg);
  const harness = validateHarnessSpec(JSON.parse(readFileSync(harnessPath, 'utf8')));
  const truth = validateTruth(JSON.parse(readFileSync(join(dir, `${s.name}.truth.json`), 'utf8')));
  const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(imagePath)));
  return { spec: s, harness, truth, photo, imagePath };
}

/** The shared real photos with their truth, those present in ../shared/data/real/; a line
 * says which are missing. */
export function loadRealPhotos(deps: EngineDeps): LoadedScene[] {
  const realDir = join(import.meta.dirname, '..', '..', '..', 'shared', 'data', 'real');
  const out: LoadedScene[] = [];
  for (const n of ['wh1_pinkblue', 'wh1_multicolor']) {
    if (!existsSync(join(realDir, `${n}.truth.json`))) {
      console.log(`(no ${n} in ${realDir}: the real photos are left out)`);
      continue;
    }
    const harness = validateHarnessSpec(JSON.parse(readFileSync(join(realDir, `${n}.harness.json`), 'utf8')));
    const truth = validateTruth(JSON.parse(readFileSync(join(realDir, `${n}.truth.json`), 'utf8')));
    const imagePath = join(realDir, `${n}.jpeg`);
    const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(imagePath)));
    out.push({ spec: { name: n, group: 'homogeneous', config: {} }, harness, truth, photo, imagePath });
  }
  return out;
}

export interface Scored {
  result: ResultFile;
  score: ImageScore;
}

export function estimateAndScore(deps: EngineDeps, scene: { harness: HarnessSpec; truth: TruthFile; photo: Photo }, opts: EstimateOptions): Scored {
  const { result } = estimateHarness(deps, scene.photo, scene.harness, opts);
  return { result, score: scoreResult(result, scene.truth, scene.harness.cable_diameter_mm / mmPerPx(scene.harness)) };
}
