// The synthetic benchmark set: groups that mirror the paper's test conditions
// (homogeneous and complex backgrounds, adjacent cables, occluded starts), each scene
// deterministic from its seed. `npm run bench` uses all of it; the test suite gates on
// the small fixed subset `REGRESSION`.

export type Group = 'homogeneous' | 'complex' | 'adjacent' | 'occluded';
export const GROUPS: Group[] = ['homogeneous', 'complex', 'adjacent', 'occluded'];

export interface SceneSpec {
  name: string;
  group: Group;
  config: Record<string, unknown>;
  /** JPEG quality, or undefined for PNG. */
  jpeg?: number;
}

/** A small deterministic PRNG so the set is the same everywhere. */
export function mulberry32(seed: number) {
  return () => {
    seed |= 0;
    seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export function scene(group: Group, index: number): SceneSpec {
  const seed = 1000 * (GROUPS.indexOf(group) + 1) + index;
  const r = mulberry32(seed);
  const pick = <T>(xs: T[]) => xs[Math.floor(r() * xs.length)]!;
  const angle = pick([0, 0, 90, 180, 270, Math.round(r() * 360)]);
  const config: Record<string, unknown> = {
    seed,
    width: pick([1100, 1280, 1400]),
    height: pick([800, 900]),
    n_cables: 6 + Math.floor(r() * 6),
    px_per_mm: 6 + r() * 4,
    cable_diameter_mm: 1.3 + r() * 0.8,
    gap_mm: 0.8 + r() * 0.4,
    repeated_colors: r() < 0.7,
    bend: 0.6 + r() * 0.8,
    lighting_gradient: r() * 0.3,
    blur_sigma: 0.4 + r() * 0.8,
    noise_sigma: 1 + r() * 4,
    exit_angle_deg: angle,
    background: 'homogeneous',
    clutter: 0,
  };
  if (group === 'complex') {
    config.background = pick(['blocks', 'marbled']);
    config.clutter = 3 + Math.floor(r() * 6);
  }
  if (group === 'adjacent') config.adjacent = true;
  if (group === 'occluded') {
    config.occluded_starts = true;
    config.background = pick(['homogeneous', 'marbled']);
  }
  const s: SceneSpec = { name: `${group}-${String(index).padStart(2, '0')}`, group, config };
  if (r() < 0.5) s.jpeg = 80 + Math.floor(r() * 15);
  return s;
}

/** The wide set (issue 15): the same four groups drawn from everything the generator can
 * do since 2026-12-18 — any connector angle, the spec written from either corner, 6–12
 * cables, backgrounds plain (sometimes as bright as a cable), blocks, marbled, stripes and
 * wood with clutter, five kinds of occluder over the starts, defocus, motion blur, noise,
 * cast shadows in any direction, JPEG 70–95. Scenes 0–39 of each group were rendered and
 * scored once before anything was tuned on them: a held-out set to keep, never to tune on
 * (tune on 100 and above). Version 2 (`wide2`, other seeds) adds mixed diameters and a
 * second row of loose cables over the starts; its scenes 0–39 are a second held-out set.
 * Version 3 (`wide3`, 2026-12-18) adds touching cables of one colour to the bundles of the
 * adjacent group; its scenes 0–39 were rendered and scored once before anything was tuned. */
export function wideScene(group: Group, index: number, version: 1 | 2 | 3 | 4 = 1): SceneSpec {
  const seed = { 1: 50_000, 2: 60_000, 3: 70_000, 4: 80_000 }[version] + 1000 * (GROUPS.indexOf(group) + 1) + index;
  const r = mulberry32(seed);
  const pick = <T>(xs: readonly T[]) => xs[Math.floor(r() * xs.length)]!;
  const range = (lo: number, hi: number) => lo + r() * (hi - lo);
  const shadowDir = range(0, 2 * Math.PI);
  const shadowLen = range(0.3, 1.2);
  const config: Record<string, unknown> = {
    seed,
    width: pick([1100, 1280, 1400]),
    height: pick([800, 900, 1000]),
    n_cables: 6 + Math.floor(r() * 7),
    px_per_mm: range(6, 10),
    cable_diameter_mm: range(1.3, 2.1),
    gap_mm: range(0.6, 1.4),
    repeated_colors: r() < 0.7,
    bend: range(0.4, 1.6),
    lighting_gradient: range(0, 0.4),
    blur_sigma: range(0.3, 1.5),
    noise_sigma: range(1, 6),
    exit_angle_deg: Math.round(range(0, 360)),
    from_second_corner: r() < 0.5,
    shadow_offset_r: [shadowLen * Math.cos(shadowDir), shadowLen * Math.sin(shadowDir)],
    shadow_strength: range(0.2, 0.5),
    background: 'homogeneous',
    clutter: 0,
  };
  if (r() < 0.3) {
    config.motion_blur_px = range(2, 6);
    config.motion_blur_deg = range(0, 180);
  }
  // Plain backgrounds: the usual light grey, one as bright as a dark, brown, grey or white
  // cable, or any mid colour.
  const plain = pick(['default', 'like-cable', 'any'] as const);
  if (plain === 'like-cable') config.background_rgb = pick([[58, 54, 56], [120, 80, 55], [140, 140, 142], [214, 212, 205]]);
  if (plain === 'any') config.background_rgb = [range(40, 230), range(40, 230), range(40, 230)];
  if (group === 'complex') {
    config.background = pick(['blocks', 'marbled', 'stripes', 'wood']);
    config.clutter = 3 + Math.floor(r() * 8);
  }
  if (group === 'adjacent') config.adjacent = true;
  if (group === 'occluded') {
    config.occluded_starts = true;
    config.occluder = pick(version === 1 ? ['clamp', 'black_tape', 'clear_tape', 'tie', 'pen'] : ['clamp', 'black_tape', 'clear_tape', 'tie', 'pen', 'second_row', 'second_row']);
    config.background = pick(['homogeneous', 'marbled', 'wood']);
  }
  // Version 2 adds mixed diameters to half the scenes.
  if (version >= 2 && r() < 0.5) config.diameter_spread = range(0.1, 0.5);
  // Version 3: bundles in which cables of one colour touch, over the whole run or over
  // 30–60 % of it before they part.
  if (version === 3 && group === 'adjacent') {
    config.same_colour_followers = range(0.3, 0.8);
    if (r() < 0.5) config.touching_share = range(0.3, 0.6);
  }
  // Version 4, `tails` (issue 16, item 2): a share of the cables loops or turns back past the
  // fan-out. Its scenes 0–29 of each group were rendered before `free_tails` was tuned
  // (2026-12-22, tenth session): the held-out set; tune on 100 and above.
  if (version === 4) config.free_tails = range(0.1, 0.35);
  const prefix = version === 4 ? 'tails' : `wide${version === 1 ? '' : version}`;
  const s: SceneSpec = { name: `${prefix}-${group}-${String(index).padStart(2, '0')}`, group, config };
  if (r() < 0.6) s.jpeg = 70 + Math.floor(r() * 26);
  return s;
}

/** `perGroup` scenes per group, indices from `first`: scenes 0–4 of each group were looked at
 * while the refinements were developed, so `first` ≥ 5 gives a held-out set. `wide` takes
 * them from `wideScene` instead. */
export type BenchmarkSetName = 'classic' | 'wide' | 'wide2' | 'wide3' | 'tails';
export function benchmarkSet(perGroup: number, first = 0, set: BenchmarkSetName = 'classic'): SceneSpec[] {
  const version = { wide: 1, wide2: 2, wide3: 3, tails: 4 } as const;
  const make = set === 'classic' ? scene : (g: Group, i: number) => wideScene(g, i, version[set]);
  return GROUPS.flatMap((g) => Array.from({ length: perGroup }, (_, i) => make(g, first + i)));
}

/** The regression gate: two scenes per group. */
export const REGRESSION: SceneSpec[] = GROUPS.flatMap((g) => [scene(g, 0), scene(g, 1)]);
