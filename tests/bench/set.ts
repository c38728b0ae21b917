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
function mulberry32(seed: number) {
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

/** `perGroup` scenes per group, indices from `first`: scenes 0–4 of each group were looked at
 * while the refinements were developed, so `first` ≥ 5 gives a held-out set. */
export function benchmarkSet(perGroup: number, first = 0): SceneSpec[] {
  return GROUPS.flatMap((g) => Array.from({ length: perGroup }, (_, i) => scene(g, first + i)));
}

/** The regression gate: two scenes per group. */
export const REGRESSION: SceneSpec[] = GROUPS.flatMap((g) => [scene(g, 0), scene(g, 1)]);
