// The engine driver: the one code path from a photo and a harness spec to a result,
// shared by the command line and the browser worker. It decodes (in WASM), plans the
// working frame, runs the per-image opencv.js work once, then calls the Rust core
// cable by cable and maps every output back to original pixels.

import type { CableResult, FittedModel, HarnessSpec, IterationSummary, ResultFile, SharedStretch, Vec2 } from '../contract/types.ts';
import { checkSpecAgainstImage, ContractError } from '../contract/validate.ts';
import { DEFAULT_CANNY, prepareFrame, type CannySettings, type OpenCv } from './cvops.ts';
import { applyAffine, densify, invertAffine, mmPerPx, planFrame, PX_PER_D_MAX, PX_PER_D_MIN, startPoints, type FramePlan } from './preprocess.ts';

/** The generated wasm-bindgen module (web/src/wasm/pkg/dlo_core.js), as far as the driver uses it. */
export interface CoreModule {
  encode_png(width: number, height: number, rgb: Uint8Array): Uint8Array;
  decode_image(bytes: Uint8Array): { width: number; height: number; orientation: number; take_rgb(): Uint8Array; free(): void };
  Engine: new (w: number, h: number, rgb: Uint8Array, dist: Float32Array, valid: Uint8Array, xMin: number, settings: string) => CoreEngine;
}

export interface CoreEngine {
  estimate_cable(cable: string, progress?: { iteration(problem: string, action: string): void } | null): string;
  /** Whether a working-frame polyline (x, y pairs) follows another. */
  follows(points: Float64Array, other: Float64Array): boolean;
  /** The longest stretch of one working-frame polyline within D/2 of another, diameters. */
  shared_run_d(points: Float64Array, other: Float64Array): number;
  /** Whether two reference colours count as one (Algorithm 2's n). */
  same_color(a: Uint8Array, b: Uint8Array): boolean;
  free(): void;
}

export interface EngineDeps {
  core: CoreModule;
  cv: OpenCv;
}

export interface Photo {
  width: number;
  height: number;
  /** Interleaved RGB in the displayed frame (EXIF orientation applied). */
  rgb: Uint8Array;
  orientation: number;
}

export type Algorithm = 'fwp' | 'bwp';

export interface EstimateOptions {
  algorithm: Algorithm;
  critique: boolean;
  pxPerD: number;
  /** Return masks, windows and skeletons per iteration for display. */
  debug?: boolean;
  canny?: CannySettings;
  /** Overrides of the initial parameters (thr1, thr2, thr3, …). */
  params?: Partial<IterationSummary['params']>;
  /** Changes beyond the paper (default: none, the paper's method). */
  refinements?: Partial<Refinements>;
  onProgress?: (p: { done: number; total: number; id: string; status: CableResult['status']; iterations: number }) => void;
  /** After every critique iteration of a cable (problem and action empty when none). */
  onIteration?: (p: { id: string; index: number; iteration: number; problem: string; action: string }) => void;
  /** Checked between cables; true stops the run with CancelledError. */
  shouldCancel?: () => boolean;
}

/** Switches for the changes beyond the paper (wasm-core/src/params.rs, `Refinements`). */
export interface Refinements {
  run_candidates: boolean;
  connected_candidates: boolean;
  local_fit: boolean;
  anchor_start: boolean;
  start_aware_choice: boolean;
  background_colors: boolean;
  bwp_reach: boolean;
  extend_to_border: boolean;
  shading_rays: boolean;
  bridge_start: boolean;
  mixed_pixels: boolean;
  exclusive_lines: boolean;
  distinct_lines: boolean;
  local_fit_span: boolean;
  forward_fallback: boolean;
  deep_shadows: boolean;
  support_check: boolean;
  connected_turns: boolean;
  wider_turns: boolean;
  centre_snap: boolean;
  real_heads: boolean;
  forward_check: boolean;
}

export const ALL_REFINEMENTS: Refinements = { run_candidates: true, connected_candidates: true, local_fit: true, anchor_start: true, start_aware_choice: true, background_colors: true, bwp_reach: true, extend_to_border: true, shading_rays: true, bridge_start: true, mixed_pixels: true, exclusive_lines: true, real_heads: true, forward_check: true, distinct_lines: true, local_fit_span: true, forward_fallback: true, deep_shadows: true, support_check: true, connected_turns: true, wider_turns: true, centre_snap: true };

/** The paper's method: every refinement off (the result records each switch). */
export const NO_REFINEMENTS: Refinements = Object.fromEntries(Object.keys(ALL_REFINEMENTS).map((k) => [k, false])) as unknown as Refinements;

export const DEFAULT_OPTIONS: EstimateOptions = { algorithm: 'bwp', critique: true, pxPerD: 4 };

export class CancelledError extends Error {
  constructor() {
    super('estimation cancelled');
    this.name = 'CancelledError';
  }
}

/** Photos above this many pixels are refused before decoding work is done on them. */
export const MAX_PIXELS = 50_000_000;

/** Decodes JPEG, PNG or WebP bytes (EXIF orientation applied) in the WASM core. */
export function decodePhoto(core: CoreModule, bytes: Uint8Array): Photo {
  let decoded;
  try {
    decoded = core.decode_image(bytes);
  } catch (e) {
    throw new Error(`cannot decode the image: ${(e as Error).message}`);
  }
  const photo = { width: decoded.width, height: decoded.height, orientation: decoded.orientation, rgb: decoded.take_rgb() };
  decoded.free();
  return photo;
}

export interface IterationDebug {
  mask_runs: [number, number][];
  windows: [number, number, number, number][];
  skeleton: Vec2[];
}

export interface CableDebug {
  id: string;
  iterations: IterationDebug[];
  /** Skeleton of the returned iteration, original pixels. */
  skeleton_px: Vec2[];
}

export interface EstimateOutput {
  result: ResultFile;
  /** Only with `debug`: everything in working-frame pixels; `plan.toWorking` maps original → working. */
  debug?: { plan: FramePlan; cables: CableDebug[]; edges: Uint8Array };
}

interface CoreEstimate {
  id: string;
  status: 'ok' | 'uncertain' | 'failed';
  polyline: Vec2[];
  skeleton: Vec2[];
  model: FittedModel | null;
  iterations: (IterationSummary & { debug?: IterationDebug })[];
  chosen_iteration: number | null;
  problems: string[];
  /** The algorithm whose estimate this is (`forward_fallback` and `support_check` may answer BWP with FWP). */
  algorithm: Algorithm;
}

interface CableRequest {
  id: string;
  color: [number, number, number];
  start: Vec2;
  length_px: number | null;
  seed: number;
  /** `distinct_lines`: curves (working frame) this cable's estimate must not follow. */
  avoid?: Vec2[][];
}

const flat = (pl: Vec2[]) => Float64Array.from(pl.flat());

/** BWP's start error of an estimate's returned iteration, working px. An FWP answer
 * (`forward_fallback`) has none and counts as infinite, so of a pair it is the one estimated
 * again; counting it as 0 (it begins at the start) measured 2 cables worse on scenes 80–99. */
const startError = (e: CoreEstimate) => e.iterations[e.chosen_iteration ?? 0]?.start_error ?? Infinity;

/** Every pair of estimated (not failed) cables of one colour, in request order. The
 * estimates are read as the pair comes up, so a pair sees what earlier pairs replaced. */
function* sameColourPairs(engine: CoreEngine, requests: CableRequest[], estimates: Map<string, CoreEstimate>) {
  for (let i = 0; i < requests.length; i++)
    for (let j = i + 1; j < requests.length; j++) {
      const [ri, rj] = [requests[i]!, requests[j]!];
      const [ei, ej] = [estimates.get(ri.id), estimates.get(rj.id)];
      if (!ei || !ej || ei.status === 'failed' || ej.status === 'failed' || !engine.same_color(Uint8Array.from(ri.color), Uint8Array.from(rj.color))) continue;
      yield { ri, rj, ei, ej };
    }
}

/**
 * `Refinements::distinct_lines`: two cables of one colour whose curves follow each other
 * cannot both be right: one took the other's line. When one's line passes clearly farther
 * from its start (by more than `margin`, one diameter), that one is estimated again with the
 * other's curve to avoid, and the new estimate replaces it if it no longer follows that
 * curve. When the two start errors are as close as that, neither is judged and both stay.
 * Returns the ids of the cables estimated again.
 */
function resolveSharedCurves(engine: CoreEngine, requests: CableRequest[], estimates: Map<string, CoreEstimate>, margin: number): Set<string> {
  const changed = new Set<string>();
  const follows = (a: CoreEstimate, b: CoreEstimate) => engine.follows(flat(a.polyline), flat(b.polyline)) || engine.follows(flat(b.polyline), flat(a.polyline));
  for (const { ri, rj, ei, ej } of sameColourPairs(engine, requests, estimates)) {
    if (!follows(ei, ej)) continue;
    const [si, sj] = [startError(ei), startError(ej)];
    if (!(Math.abs(si - sj) > margin)) continue;
    const [thief, owner] = si > sj ? [ri, ej] : [rj, ei];
    changed.add(thief.id);
    let again: CoreEstimate;
    try {
      again = JSON.parse(engine.estimate_cable(JSON.stringify({ ...thief, avoid: [owner.polyline] }))) as CoreEstimate;
    } catch {
      continue; // the first estimate stands
    }
    if (again.status !== 'failed' && !follows(again, owner)) estimates.set(thief.id, again);
  }
  return changed;
}

/** Two curves of one colour running together this long (diameters, within D/2) flag each
 * other: two cables cannot lie on one path. Enhanced BWP-C on the synthetic scenes 0–79 and
 * 240–279 flags 17 pairs, none of two correct cables (correct pairs of one colour there
 * share under 3 D). */
export const SHARED_STRETCH_D = 5;

/** What a cable's `shares_curve_with` means, in one sentence for the app and the command line. */
export function sharesCurveText(list: SharedStretch[]): string {
  const others = list.map((s) => `${s.id} for ${s.length_d.toFixed(1)} D`).join(', ');
  return `its curve runs on the curve of ${others} (same colour): one of the two is wrong there`;
}

/** For each cable, the other cables of its colour whose curves its own runs along for
 * `SHARED_STRETCH_D` or more (`CableResult.shares_curve_with`). */
function sharedStretches(engine: CoreEngine, requests: CableRequest[], estimates: Map<string, CoreEstimate>): Map<string, SharedStretch[]> {
  const out = new Map<string, SharedStretch[]>();
  for (const { ri, rj, ei, ej } of sameColourPairs(engine, requests, estimates)) {
    const [a, b] = [flat(ei.polyline), flat(ej.polyline)];
    const length = Math.max(engine.shared_run_d(a, b), engine.shared_run_d(b, a));
    if (!(length >= SHARED_STRETCH_D)) continue;
    const length_d = Math.round(length * 10) / 10;
    out.set(ri.id, [...(out.get(ri.id) ?? []), { id: rj.id, length_d }]);
    out.set(rj.id, [...(out.get(rj.id) ?? []), { id: ri.id, length_d }]);
  }
  return out;
}

/** Estimates every cable of `spec` not excluded. Bad input throws one readable error. */
export function estimateHarness(deps: EngineDeps, photo: Photo, spec: HarnessSpec, options: EstimateOptions): EstimateOutput {
  const t0 = performance.now();
  const { pxPerD } = options;
  if (!(Number.isFinite(pxPerD) && pxPerD >= PX_PER_D_MIN && pxPerD <= PX_PER_D_MAX))
    throw new ContractError('px_per_d', `must be between ${PX_PER_D_MIN} and ${PX_PER_D_MAX}, got ${pxPerD}`);
  if (options.algorithm !== 'fwp' && options.algorithm !== 'bwp')
    throw new ContractError('algorithm', `must be fwp or bwp, got ${String(options.algorithm)}`);
  checkSpecAgainstImage(spec, photo.width, photo.height);
  const mmpp = mmPerPx(spec);
  const plan = planFrame(spec, photo.width, photo.height, pxPerD);
  const notices: string[] = [];
  if (plan.dPx < pxPerD)
    notices.push(`the cables are ${plan.dPx.toFixed(1)} px wide in the photo, fewer than the ${pxPerD} px/D asked for: the photo is upsampled`);

  const tPre = performance.now();
  const frame = prepareFrame(deps.cv, photo.rgb, photo.width, photo.height, plan, options.canny ?? DEFAULT_CANNY);
  const preprocessMs = performance.now() - tPre;

  const workingStarts = new Map([...startPoints(spec)].map(([id, p]) => [id, applyAffine(plan.toWorking, p)]));
  const settings = {
    px_per_d: pxPerD,
    px_per_mm: plan.pxPerMm,
    algorithm: options.algorithm,
    critique: options.critique,
    all_colors: spec.cables.map((c) => c.color_rgb),
    all_starts: spec.cables.map((c) => workingStarts.get(c.id)!),
    debug: options.debug === true,
    initial: options.params ? { ...defaultParams(pxPerD), ...options.params } : null,
    refinements: { ...NO_REFINEMENTS, ...options.refinements },
  };
  const xMin = Math.max(0, Math.floor(plan.xConnector) - 1);
  const engine = new deps.core.Engine(frame.width, frame.height, frame.rgb, frame.edgeDist, frame.valid, xMin, JSON.stringify(settings));
  const toOriginal = invertAffine(plan.toWorking);
  const excluded = new Set(spec.exclude ?? []);
  const targets = spec.cables.filter((c) => !excluded.has(c.id));
  const cables: CableResult[] = [];
  const debugCables: CableDebug[] = [];
  const tCables = performance.now();
  const requests: CableRequest[] = [];
  const estimates = new Map<string, CoreEstimate>();
  let shared = new Map<string, SharedStretch[]>();
  const failures = new Map<string, string>();
  const elapsed = new Map<string, number>();
  try {
    targets.forEach((c, k) => {
      if (options.shouldCancel?.()) throw new CancelledError();
      const request: CableRequest = {
        id: c.id,
        color: c.color_rgb,
        start: workingStarts.get(c.id)!,
        length_px: c.length_mm !== undefined ? c.length_mm * plan.pxPerMm : null,
        seed: k + 1,
      };
      requests.push(request);
      const tc = performance.now();
      try {
        let iteration = 0;
        const sink = options.onIteration
          ? { iteration: (problem: string, action: string) => options.onIteration!({ id: c.id, index: k, iteration: ++iteration, problem, action }) }
          : null;
        const est = JSON.parse(engine.estimate_cable(JSON.stringify(request), sink)) as CoreEstimate;
        estimates.set(c.id, est);
        options.onProgress?.({ done: k + 1, total: targets.length, id: c.id, status: est.status, iterations: est.iterations.length });
      } catch (e) {
        failures.set(c.id, (e as Error).message);
        options.onProgress?.({ done: k + 1, total: targets.length, id: c.id, status: 'failed', iterations: 0 });
      }
      elapsed.set(c.id, performance.now() - tc);
    });
    if (settings.refinements.distinct_lines && options.algorithm === 'bwp') {
      const tr = performance.now();
      const changed = resolveSharedCurves(engine, requests, estimates, pxPerD);
      // The second estimates' time is shared out among the cables estimated again.
      for (const id of changed) elapsed.set(id, elapsed.get(id)! + (performance.now() - tr) / changed.size);
    }
    shared = sharedStretches(engine, requests, estimates);
  } finally {
    engine.free();
  }
  for (const c of targets) {
    const est = estimates.get(c.id);
    if (!est) {
      cables.push({ id: c.id, label: c.label, status: 'failed', polyline: [], iterations: 0, problems: [], error: failures.get(c.id) ?? 'not estimated' });
      continue;
    }
    const polyline = densify(est.polyline.map((p) => applyAffine(toOriginal, p)), plan.dPx * 0.9);
    cables.push({
      id: c.id,
      label: c.label,
      status: est.status,
      polyline: est.status === 'failed' ? [] : polyline.map(round3),
      iterations: est.iterations.length,
      problems: est.problems,
      model: est.model,
      ...(est.algorithm !== options.algorithm ? { algorithm: est.algorithm } : {}),
      ...(shared.has(c.id) ? { shares_curve_with: shared.get(c.id) } : {}),
      elapsed_ms: round3v(elapsed.get(c.id) ?? 0),
      history: est.iterations.map(({ debug: _debug, ...rest }) => rest),
    });
    if (options.debug)
      debugCables.push({
        id: c.id,
        iterations: est.iterations.map((i) => i.debug!).filter(Boolean),
        skeleton_px: est.skeleton.map((p) => round3(applyAffine(toOriginal, p))),
      });
  }
  const cablesMs = performance.now() - tCables;
  const result: ResultFile = {
    version: 1,
    image_size: [photo.width, photo.height],
    mm_per_px: mmpp,
    cables,
    elapsed_ms: round3v(performance.now() - t0),
    ...(spec.image ? { image: spec.image } : {}),
    algorithm: options.algorithm,
    critique: options.critique,
    px_per_d: pxPerD,
    refinements: settings.refinements,
    frame: { matrix: plan.toWorking, size: plan.size, px_per_d: pxPerD },
    timings_ms: { preprocess: round3v(preprocessMs), cables: round3v(cablesMs) },
    notices,
  };
  const out: EstimateOutput = { result };
  if (options.debug) out.debug = { plan, cables: debugCables, edges: frame.edges };
  return out;
}

/** The core's initial parameters (wasm-core/src/params.rs), for partial overrides. */
export function defaultParams(pxPerD: number): IterationSummary['params'] {
  return { thr1: 60, thr2: 1.5, thr3: 1, ws_depth: 2 * pxPerD, ws_half_height: 1.5 * pxPerD, mpc_max: 5, mp_max: 10 };
}

const round3v = (v: number) => Math.round(v * 1000) / 1000;
const round3 = (p: Vec2): Vec2 => [round3v(p[0]), round3v(p[1])];
