// The free-cable benchmark set (issue 16): loose cables with no connector, four groups, each
// scene deterministic from its seed. Scenes 0–29 of each group were rendered and scored once
// before anything was tuned on them (2026-12-22): the held-out set, never to tune on. Tune on
// 100 and above.

import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { writeScene } from '../../web/src/cli/synth.ts';
import { scoreResult, type ImageScore } from '../../web/src/contract/scoring.ts';
import type { FreeSpec, ResultFile, TruthFile } from '../../web/src/contract/types.ts';
import { validateFreeSpec, validateTruth } from '../../web/src/contract/validate.ts';
import { decodePhoto, estimateSpec, type EngineDeps, type EstimateOptions, type Photo } from '../../web/src/engine/driver.ts';
import { mulberry32 } from './set.ts';

export type FreeGroup = 'plain' | 'loops' | 'crowded' | 'cluttered';
export const FREE_GROUPS: FreeGroup[] = ['plain', 'loops', 'crowded', 'cluttered'];

export interface FreeSceneSpec {
  name: string;
  group: FreeGroup;
  config: Record<string, unknown>;
  jpeg?: number;
}

/** One scene: plain backgrounds and a few cables; loops and U-turns; 6–10 cables with
 *  colours repeating and ends hidden under others; complex backgrounds with clutter, blur,
 *  noise and JPEG. Diameters 4–20 px throughout. */
export function freeScene(group: FreeGroup, index: number): FreeSceneSpec {
  const seed = 90_000 + 1000 * (FREE_GROUPS.indexOf(group) + 1) + index;
  const r = mulberry32(seed);
  const pick = <T>(xs: readonly T[]) => xs[Math.floor(r() * xs.length)]!;
  const range = (lo: number, hi: number) => lo + r() * (hi - lo);
  const [width, height] = pick([[960, 720], [1280, 900], [800, 800], [1100, 800]] as const);
  const shadowDir = range(0, 2 * Math.PI);
  const shadowLen = range(0.3, 1.2);
  const config: Record<string, unknown> = {
    seed,
    width,
    height,
    n_cables: 1 + Math.floor(r() * 4),
    diameter_px: range(4, 20),
    loops: range(0, 0.6),
    u_turns: range(0, 0.8),
    from_border: range(0, 0.4),
    hidden_ends: 0,
    start_dir_share: 0.5,
    repeated_colors: false,
    lighting_gradient: range(0, 0.3),
    blur_sigma: range(0.3, 1.2),
    noise_sigma: range(1, 5),
    shadow_offset_r: [shadowLen * Math.cos(shadowDir), shadowLen * Math.sin(shadowDir)],
    shadow_strength: range(0.2, 0.5),
    mm_per_px: range(0.1, 0.3),
  };
  const plain = pick(['default', 'like-cable', 'any'] as const);
  if (plain === 'like-cable') config.background_rgb = pick([[58, 54, 56], [120, 80, 55], [140, 140, 142], [214, 212, 205]]);
  if (plain === 'any') config.background_rgb = [range(40, 230), range(40, 230), range(40, 230)];
  if (group === 'loops') {
    config.n_cables = 2 + Math.floor(r() * 4);
    config.loops = range(0.8, 2);
    config.u_turns = range(0.5, 1.5);
  }
  if (group === 'crowded') {
    config.n_cables = 6 + Math.floor(r() * 5);
    config.repeated_colors = r() < 0.7;
    config.hidden_ends = range(0.1, 0.4);
    config.diameter_px = range(4, 12);
  }
  if (group === 'cluttered') {
    config.n_cables = 3 + Math.floor(r() * 5);
    config.background = pick(['blocks', 'marbled', 'stripes', 'wood', 'homogeneous']);
    config.clutter = 3 + Math.floor(r() * 10);
    config.repeated_colors = r() < 0.5;
    config.hidden_ends = range(0, 0.3);
    if (r() < 0.3) {
      config.motion_blur_px = range(2, 6);
      config.motion_blur_deg = range(0, 180);
    }
    if (r() < 0.4) config.diameter_spread = range(0.1, 0.5);
  }
  const s: FreeSceneSpec = { name: `free-${group}-${String(index).padStart(2, '0')}`, group, config };
  if (group === 'cluttered' ? r() < 0.7 : r() < 0.3) s.jpeg = 70 + Math.floor(r() * 26);
  return s;
}

export function freeSet(perGroup: number, first: number): FreeSceneSpec[] {
  return FREE_GROUPS.flatMap((g) => Array.from({ length: perGroup }, (_, i) => freeScene(g, first + i)));
}

export interface LoadedFreeScene {
  spec: FreeSceneSpec;
  free: FreeSpec;
  truth: TruthFile;
  photo: Photo;
}

/** Renders the scene into `dir` once, then reads it back as any user's files would be. */
export async function loadFreeScene(deps: EngineDeps, dir: string, s: FreeSceneSpec): Promise<LoadedFreeScene> {
  const specPath = join(dir, `${s.name}.harness.json`);
  const imagePath = join(dir, `${s.name}.${s.jpeg ? 'jpg' : 'png'}`);
  if (!existsSync(specPath) || !existsSync(imagePath)) await writeScene(dir, s.name, s.config, s.jpeg, 'free');
  const free = validateFreeSpec(JSON.parse(readFileSync(specPath, 'utf8')));
  const truth = validateTruth(JSON.parse(readFileSync(join(dir, `${s.name}.truth.json`), 'utf8')));
  const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(imagePath)));
  return { spec: s, free, truth, photo };
}

/** Estimates and scores one free scene, each cable at its own diameter. */
export function estimateAndScoreFree(deps: EngineDeps, sc: LoadedFreeScene, opts: EstimateOptions): { result: ResultFile; score: ImageScore } {
  const { result } = estimateSpec(deps, sc.photo, sc.free, opts);
  const own = Object.fromEntries(sc.free.cables.filter((c) => c.diameter_px !== undefined).map((c) => [c.id, c.diameter_px!]));
  return { result, score: scoreResult(result, sc.truth, sc.free.cable_diameter_px!, own) };
}
