// The engine driver: the one code path from a photo and a harness spec to a result,
// shared by the command line and the browser worker. It decodes (in WASM), plans the
// working frame, runs the per-image opencv.js work once, then calls the Rust core
// cable by cable and maps every output back to original pixels.

import { isFreeSpec, type AnySpec, type CableResult, type FittedModel, type HarnessSpec, type IterationSummary, type ResultFile, type SharedStretch, type Vec2 } from '../contract/types.ts';
import { estimateFreeCables } from './free.ts';
import { checkSpecAgainstImage, ContractError } from '../contract/validate.ts';
import { preparedOnce, prepareFrame, type OpenCv, type PreparedFrames } from './cvops.ts';
import { BEST_PIPELINE, DEFAULT_CANNY, initialParams, type CannySettings, type PipelineOptions } from './pipeline-options.generated.ts';
export { BEST_PIPELINE, PAPER_PIPELINE, REFINEMENTS, initialParams, type PipelineOptions, type Refinement } from './pipeline-options.generated.ts';
import { applyAffine, composeAffine, densify, flipRows, flipsRows, invertAffine, mmPerPx, moveSpecPoints, planFrame, PX_PER_D_MAX, PX_PER_D_MIN, quantiseSpecPoints, quarterTurnAffine, quarterTurns, rowFlipAffine, startPoints, type FramePlan } from './preprocess.ts';

/** What a profiled run's core reports (`profile.rs`): milliseconds and entries per stage. */
export interface CoreProfile {
  ms: Record<string, number>;
  calls: Record<string, number>;
}

/** The core's profile when the run asked for one (counting stops). */
export function takeProfile(core: CoreModule, options: Pick<EstimateOptions, 'profile'>): CoreProfile | undefined {
  return options.profile ? (JSON.parse(core.take_profile()) as CoreProfile) : undefined;
}

/** The generated wasm-bindgen module (web/src/wasm/pkg/dlo_core.js), as far as the driver uses it. */
export interface CoreModule {
  encode_png(width: number, height: number, rgb: Uint8Array): Uint8Array;
  /** Brightness below the middle row less above it (`decode::row_brightness_moment`). */
  row_brightness_moment(rgb: Uint8Array, width: number, height: number): number;
  /** RGB turned clockwise by whole quarter turns (`decode::turn_quarters`). */
  turn_quarters(rgb: Uint8Array, width: number, height: number, turns: number): Uint8Array;
  /** Options (JSON) with the named changes (JSON list) switched off (`requests::pipeline_without`). */
  pipeline_without(options: string, names: string): string;
  /** Options (JSON) as one switch per change, JSON (`options::refinement_flags`). */
  refinement_flags(options: string): string;
  /** Starts counting milliseconds per stage of the method (`profile.rs`). */
  start_profile(): void;
  /** The milliseconds per stage since `start_profile`, JSON; stops counting. */
  take_profile(): string;
  /** RGBA to RGB (`decode::rgba_to_rgb`): a video frame or an adopted photo. */
  rgba_to_rgb(rgba: Uint8Array): Uint8Array;
  /** Live mode's free cables followed to a frame (`start_tracking`; JSON in and out, `engine/start-track.ts`). */
  follow_starts(rgb: Uint8Array, width: number, height: number, request: string): string;
  decode_image(bytes: Uint8Array): { width: number; height: number; orientation: number; irregularity: string | undefined; take_rgb(): Uint8Array; free(): void };
  Engine: new (w: number, h: number, rgb: Uint8Array, dist: Float32Array, valid: Uint8Array, xMin: number, settings: string) => CoreEngine;
}

export interface CoreEngine {
  estimate_cable(cable: string, progress?: { iteration(problem: string, action: string): void } | null): string;
  /** One free cable (`pipeline::free`, issue 16). */
  estimate_free_cable(cable: string): string;
  /** The pass over the free cables estimated (`pipeline::trim_shared_tails`): changed estimates by id. */
  finish_free_cables(): string;
  /** The harness-level pass over every cable estimated so far (`pipeline::harness`). */
  finish_harness(): string;
  /** Takes over `donor`'s memo when both hold the same frame under settings that fill it
   *  alike (`bindings::Engine::adopt_cache`); true when taken. */
  adopt_cache(donor: CoreEngine): boolean;
  free(): void;
}

/** The core's engine of a harness estimate, kept by the caller for the next estimate of the
 *  same photo (live mode's second pass), whose engine then takes over its memo of colour
 *  evidence, masks and BWP lines. The caller frees `engine` when done. */
export interface EngineKept {
  engine?: CoreEngine;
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
  /** The file broke its format's rules in a way the decoder read past (`decode.rs`). */
  irregularity?: string;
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
  /** The pipeline's options by stage (wasm-core/src/options.rs). Default `BEST_PIPELINE`;
   *  `PAPER_PIPELINE` is the paper's method. */
  pipeline?: PipelineOptions;
  /** Changes switched off from `pipeline` (ablation; names in `REFINEMENTS`). */
  without?: readonly string[];
  onProgress?: (p: { done: number; total: number; id: string; status: CableResult['status']; iterations: number }) => void;
  /** After every critique iteration of a cable (problem and action empty when none). */
  onIteration?: (p: { id: string; index: number; iteration: number; problem: string; action: string }) => void;
  /** Checked between cables; true stops the run with CancelledError. */
  shouldCancel?: () => boolean;
  /** Count the core's time per stage of the method into `timings_ms` (`bench:speed`). */
  profile?: boolean;
  /** Frames already prepared for this photo (`cvops.preparedOnce`); filled as it goes. One per photo. */
  prepared?: PreparedFrames;
  /** Keeps the core's engine for the next estimate of this photo (`EngineKept`). One per photo. */
  kept?: EngineKept;
}

/** The pipeline without the named changes (ablation, `--without a,b`): the core's
 *  `options::Refinement::switch_off`, which takes the levels built on a change along. */
export function pipelineWithout(core: CoreModule, names: readonly string[], from: PipelineOptions = BEST_PIPELINE): PipelineOptions {
  try {
    return JSON.parse(core.pipeline_without(JSON.stringify(from), JSON.stringify(names))) as PipelineOptions;
  } catch (e) {
    throw new ContractError('without', errorMessage(e).replace(/^without: /, ''));
  }
}

export const DEFAULT_OPTIONS: EstimateOptions = { algorithm: 'bwp', critique: true, pxPerD: 4 };

export class CancelledError extends Error {
  constructor() {
    super('estimation cancelled');
    this.name = 'CancelledError';
  }
}

/** The largest resized photo and working frame planned (pixels): opencv.js holds a few
 *  bytes per pixel of each in 32-bit WebAssembly memory; the frames of every photo in the
 *  synthetic sets and the real photos stay under 2 megapixels at 8 px/D. */
export const MAX_WORKING_PIXELS = 25_000_000;

/** Narrowest cable that can be followed, original pixels: under one pixel it is no longer
 *  a region of colour with two edges (Algorithm 1 needs both). */
export const MIN_CABLE_PX = 1;

/** A photo whose pixels' chroma (max − min channel) stays under this at its 99th
 *  percentile carries no colour to segment by (Algorithm 1 compares colours). */
export const GRAY_CHROMA = 12;

/** One sentence from anything thrown: opencv.js throws numbers (an exception pointer),
 *  wasm-bindgen may throw strings. Never "undefined". */
export function errorMessage(e: unknown): string {
  if (e instanceof Error) return e.message || e.name;
  if (typeof e === 'string') return e || 'an empty error';
  if (typeof e === 'number') return `an internal error in the image library (code ${e})`;
  try {
    return `an unexpected error (${JSON.stringify(e) ?? String(e)})`;
  } catch {
    return 'an unexpected error';
  }
}

/** Decodes JPEG, PNG or WebP bytes (EXIF orientation applied) in the WASM core. */
export function decodePhoto(core: CoreModule, bytes: Uint8Array): Photo {
  let decoded;
  try {
    decoded = core.decode_image(bytes);
  } catch (e) {
    throw new Error(`cannot decode the image: ${errorMessage(e)}`);
  }
  const irregularity = decoded.irregularity;
  const photo: Photo = { width: decoded.width, height: decoded.height, orientation: decoded.orientation, rgb: decoded.take_rgb() };
  if (irregularity) photo.irregularity = irregularity;
  decoded.free();
  return photo;
}

/** The 99th percentile of the photo's chroma, over a sample of at most ~100 000 pixels. */
export function chromaP99(rgb: Uint8Array): number {
  const n = rgb.length / 3;
  const step = Math.max(1, Math.floor(n / 100_000));
  const hist = new Uint32Array(256);
  let count = 0;
  for (let i = 0; i < n; i += step) {
    const [r, g, b] = [rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!];
    hist[Math.max(r, g, b) - Math.min(r, g, b)]!++;
    count++;
  }
  let seen = 0;
  for (let c = 0; c < 256; c++) {
    seen += hist[c]!;
    if (seen >= 0.99 * count) return c;
  }
  return 255;
}

/**
 * Plausibility before work: what makes the planned estimation impossible is refused with
 * the field to change, before opencv.js allocates anything.
 */
export function checkPlan(spec: HarnessSpec, plan: FramePlan, width: number, targets: number): void {
  if (targets === 0) throw new ContractError('exclude', `excludes all ${spec.cables.length} cables: there is nothing to estimate`);
  const [a, b] = [spec.connector.first_corner, spec.connector.second_corner];
  const edgePx = Math.hypot(b[0] - a[0], b[1] - a[1]);
  if (!(plan.dPx >= MIN_CABLE_PX))
    throw new ContractError(
      'cable_diameter_mm',
      `${spec.cable_diameter_mm} mm is ${plan.dPx.toPrecision(2)} px in this photo (the connector's ${spec.connector.width_mm} mm span ${edgePx.toFixed(1)} px between the corners), under the ${MIN_CABLE_PX} px a cable needs to be followed; check cable_diameter_mm, connector.width_mm and the corners`,
    );
  const mp = (v: Vec2) => (v[0] * v[1]) / 1e6;
  for (const [what, size] of [['resized photo', plan.resized], ['working frame', plan.size]] as const)
    if (size[0] * size[1] > MAX_WORKING_PIXELS)
      throw new ContractError(
        'px_per_d',
        `${plan.pxPerD} px/D with cables ${plan.dPx.toFixed(1)} px wide makes a ${size[0]}×${size[1]} ${what} (${mp(size).toFixed(0)} megapixels, the limit is ${MAX_WORKING_PIXELS / 1e6}); lower px/D or check cable_diameter_mm`,
      );
  // The cables must have room on their side of the connector (2 D at least).
  if (plan.size[0] - plan.xConnector < 2 * plan.pxPerD)
    throw new ContractError('exit_side', `the cables would leave the connector towards the ${plan.size[0] - plan.xConnector < 1 ? 'outside' : 'edge'} of the ${width}-px-wide photo, with no room to follow them; flip exit_side (or swap the corners)`);
}

/** A harness cable is followed away from the connector, so each of its `via_px` points must lie
 *  farther from the connector edge than the one before (and than the start). */
function checkViaOrder(spec: HarnessSpec, starts: Map<string, Vec2>, via: Map<string, Vec2[]>): void {
  spec.cables.forEach((c, i) => {
    let before = starts.get(c.id)![0];
    via.get(c.id)?.forEach((p, k) => {
      if (!(p[0] > before))
        throw new ContractError(
          `cables[${i}].via_px[${k}]`,
          k === 0
            ? 'is no farther from the connector than the cable\'s start: a via point lies on the cable beyond its start'
            : `is no farther from the connector than via_px[${k - 1}]: list the points in the order the cable passes them from its start`,
        );
      before = p[0];
    });
  });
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
  /** What each cable's `confidence` was computed from (`pipeline::confidence`), for calibration. */
  evidence: { names: string[]; cables: Record<string, number[]> };
  /** Only with `profile`: how many times each stage of the core was entered. */
  stageCalls?: Record<string, number>;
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
  /** The share of the curve not on its own mask. */
  unsupported_share?: number;
  /** `free_tails`: where the tracked tail begins (working frame), its junctions and end. */
  free_tail_from?: Vec2;
  junctions?: number;
  end?: NonNullable<CableResult['end']>;
}

interface CableRequest {
  id: string;
  color: [number, number, number];
  start: Vec2;
  length_px: number | null;
  seed: number;
  /** `via_px` in the working frame, quantised like the starts. */
  via: Vec2[];
}

/** What `CoreEngine.finish_harness` returns. */
interface HarnessPass {
  /** Cables estimated again by `line_assignment`, with their current estimates. */
  estimated_again: string[];
  estimates: Record<string, CoreEstimate>;
  shared: [string, SharedStretch[]][];
  /** Per estimated cable: its confidence and the evidence (`evidence_names`) it came from. */
  confidence: Record<string, { value: number; evidence: number[] }>;
  evidence_names: string[];
}

/** Two curves of one colour running together this long (diameters, within D/2) flag each
 *  other (`pipeline::harness::SHARED_STRETCH_D`, shown here for the app's help text). */
export const SHARED_STRETCH_D = 5;

/** What a cable's `shares_curve_with` means, in one sentence for the app and the command line. */
export function sharesCurveText(list: SharedStretch[]): string {
  const others = list.map((s) => `${s.id} for ${s.length_d.toFixed(1)} D`).join(', ');
  return `its curve runs on the curve of ${others} (same colour): one of the two is wrong there`;
}

/** The row of a cable the engine gave no estimate for (it threw: `error`). */
export function failedCable(c: { id: string; label?: string }, error = 'not estimated'): CableResult {
  return { id: c.id, label: c.label, status: 'failed', polyline: [], iterations: 0, problems: [], error };
}

/** What both kinds of estimate give the result in common. */
interface EstimatedCommon {
  status: CableResult['status'];
  iterations: (IterationSummary & { debug?: IterationDebug })[];
  problems: string[];
  unsupported_share?: number;
  junctions?: number;
  end?: NonNullable<CableResult['end']>;
}

/** The result's row for an estimated cable of either kind: its curve in the photo's pixels,
 *  and `extra` (the kind's own fields) after the common ones. An irregular photo's curves
 *  cannot be vouched for. */
export function estimatedCable(c: { id: string; label?: string }, est: EstimatedCommon, polyline: Vec2[], irregular: boolean, elapsedMs: number, extra: Partial<CableResult>): CableResult {
  return {
    id: c.id,
    label: c.label,
    status: irregular && est.status === 'ok' ? 'uncertain' : est.status,
    polyline: est.status === 'failed' ? [] : polyline.map(round3),
    iterations: est.iterations.length,
    problems: est.problems,
    ...extra,
    ...(est.unsupported_share !== undefined ? { unsupported_share: est.unsupported_share } : {}),
    ...(est.junctions !== undefined ? { junctions: est.junctions } : {}),
    ...(est.end !== undefined ? { end: est.end } : {}),
    elapsed_ms: round3v(elapsedMs),
    history: est.iterations.map(({ debug: _debug, ...rest }) => rest),
  };
}

/** The result's `timings_ms`: the totals, the preprocessing per operation and, when the run
 *  was profiled, the core's milliseconds per stage of the method (`profile.rs`). */
export function stageTimings(preprocessMs: number, preprocessing: Record<string, number>, cablesMs: number, profile?: CoreProfile): Record<string, number> {
  const all = { preprocess: preprocessMs, cables: cablesMs, ...preprocessing, ...profile?.ms };
  return Object.fromEntries(Object.entries(all).map(([k, v]) => [k, round3v(v)]));
}

/** A working-frame curve in the photo's pixels, points at most 0.9 D apart (the contract's spacing). */
export function curveInPhoto(curve: Vec2[], toOriginal: FramePlan['toWorking'], dPx: number): Vec2[] {
  return densify(curve.map((p) => applyAffine(toOriginal, p)), dPx * 0.9);
}

/** What the result says about the photo itself, for either kind of spec: upsampled, read
 *  leniently, or with almost no colour for a spec of coloured cables. */
export function photoNotices(photo: Photo, targets: { color_rgb: [number, number, number] }[], dPx: number, pxPerD: number): string[] {
  const notices: string[] = [];
  if (dPx < pxPerD) notices.push(`the cables are ${dPx.toFixed(1)} px wide in the photo, fewer than the ${pxPerD} px/D asked for: the photo is upsampled`);
  if (photo.irregularity) notices.push(`${photo.irregularity}; no cable is reported ok`);
  const chroma = chromaP99(photo.rgb);
  const colourful = targets.some((c) => Math.max(...c.color_rgb) - Math.min(...c.color_rgb) > 2 * GRAY_CHROMA);
  if (chroma < GRAY_CHROMA && colourful)
    notices.push(`the photo has almost no colour (99 % of its pixels within ${chroma} levels of grey) but the spec names coloured cables: colour segmentation cannot tell them apart, so the curves may be meaningless`);
  return notices;
}

/** Estimates either kind of spec: a harness (`estimateHarness`) or free cables
 *  (`estimateFreeCables`, a spec with no connector). */
export function estimateSpec(deps: EngineDeps, photo: Photo, spec: AnySpec, options: EstimateOptions): EstimateOutput {
  return isFreeSpec(spec) ? estimateFreeCables(deps, photo, spec, options) : estimateHarness(deps, photo, spec, options);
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
  checkOptions(options);
  const pipeline = options.without?.length ? pipelineWithout(deps.core, options.without, options.pipeline) : (options.pipeline ?? BEST_PIPELINE);
  const mmpp = mmPerPx(spec);
  // `quarter_turn_first`, then `mirror_canonical` (preprocess.ts; not in the paper's
  // method): planned on the photo turned by whole quarter turns and, for one of every mirror
  // pair, its rows flipped. The
  // spec's points are quantised to 1/1024 px there, so that a photo and its mirror image
  // give one spec bit for bit.
  const tOrient = performance.now();
  const turns = quarterTurns(spec);
  const [tw, th] = turns % 2 ? [photo.height, photo.width] : [photo.width, photo.height];
  const quarter = quarterTurnAffine(turns, photo.width, photo.height);
  const quarterRgb = turns ? deps.core.turn_quarters(photo.rgb, photo.width, photo.height, turns) : photo.rgb;
  const flipped = pipeline.preprocessing.mirror_canonical && flipsRows(moveSpecPoints(spec, quarter), () => deps.core.row_brightness_moment(quarterRgb, tw, th));
  const turn = flipped ? composeAffine(rowFlipAffine(th), quarter) : quarter;
  const turnedRgb = flipped ? flipRows(quarterRgb, tw, th) : quarterRgb;
  const orientMs = performance.now() - tOrient;
  const turnedSpec = quantiseSpecPoints(moveSpecPoints(spec, turn));
  const turnedPlan = planFrame(turnedSpec, tw, th, pxPerD);
  const plan: FramePlan = { ...turnedPlan, toWorking: composeAffine(turnedPlan.toWorking, turn) };
  const excluded = new Set(spec.exclude ?? []);
  const targets = spec.cables.filter((c) => !excluded.has(c.id));
  checkPlan(spec, plan, photo.width, targets.length);
  const notices = photoNotices(photo, targets, plan.dPx, pxPerD);

  const tPre = performance.now();
  const canny = options.canny ?? DEFAULT_CANNY;
  const frame = preparedOnce(options.prepared, `harness ${turns} ${flipped}`, () => prepareFrame(deps.cv, turnedRgb, tw, th, turnedPlan, canny), turnedPlan, canny);
  const preprocessMs = performance.now() - tPre + orientMs;

  // Invariance (our rule `one_harness_one_result`): the engine sees the harness in one
  // order, by working-frame start from top (+x is the exit, so this is the spec's order
  // when the exit side is right), and each cable's random splits are seeded by its place
  // in that order, so describing one harness two ways (corners swapped, cables reversed,
  // exit side flipped) gives it the same input. Starts are quantised to 1/1024 px so that
  // two ways of computing one point agree bit for bit.
  const quantise = (v: number) => Math.round(v * 1024) / 1024;
  const workingStarts = new Map([...startPoints(turnedSpec)].map(([id, p]) => [id, applyAffine(turnedPlan.toWorking, p).map(quantise) as Vec2]));
  const byStart = (a: HarnessSpec['cables'][number], b: HarnessSpec['cables'][number]) => {
    const [pa, pb] = [workingStarts.get(a.id)!, workingStarts.get(b.id)!];
    return pb[1] - pa[1] || pa[0] - pb[0];
  };
  const workingVia = new Map(targets.map((c) => [c.id, (c.via_px ?? []).map((p) => applyAffine(plan.toWorking, p).map(quantise) as Vec2)]));
  checkViaOrder(spec, workingStarts, workingVia);
  const harness = [...spec.cables].sort(byStart);
  const ordered = [...targets].sort(byStart);
  const settings = {
    px_per_d: pxPerD,
    px_per_mm: plan.pxPerMm,
    algorithm: options.algorithm,
    critique: options.critique,
    all_colors: harness.map((c) => c.color_rgb),
    debug: options.debug === true,
    initial: options.params ? { ...initialParams(pxPerD), ...options.params } : null,
    pipeline,
  };
  const xMin = Math.max(0, Math.floor(plan.xConnector) - 1);
  const engine = new deps.core.Engine(frame.width, frame.height, frame.rgb, frame.edgeDist, frame.valid, xMin, JSON.stringify(settings));
  if (options.kept?.engine) {
    engine.adopt_cache(options.kept.engine);
    options.kept.engine.free();
    delete options.kept.engine;
  }
  const toOriginal = invertAffine(plan.toWorking);
  const cables: CableResult[] = [];
  const debugCables: CableDebug[] = [];
  const tCables = performance.now();
  if (options.profile) deps.core.start_profile();
  const estimates = new Map<string, CoreEstimate>();
  let shared = new Map<string, SharedStretch[]>();
  let confidence: HarnessPass['confidence'] = {};
  let evidenceNames: string[] = [];
  const failures = new Map<string, string>();
  const elapsed = new Map<string, number>();
  try {
    ordered.forEach((c, k) => {
      if (options.shouldCancel?.()) throw new CancelledError();
      const request: CableRequest = {
        id: c.id,
        color: c.color_rgb,
        start: workingStarts.get(c.id)!,
        length_px: c.length_mm !== undefined ? c.length_mm * plan.pxPerMm : null,
        seed: k + 1,
        via: workingVia.get(c.id)!,
      };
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
        failures.set(c.id, errorMessage(e));
        options.onProgress?.({ done: k + 1, total: targets.length, id: c.id, status: 'failed', iterations: 0 });
      }
      elapsed.set(c.id, performance.now() - tc);
    });
    // The harness-level pass, in the core: `line_assignment`, then the shared-curve flags.
    const tr = performance.now();
    const pass = JSON.parse(engine.finish_harness()) as HarnessPass;
    for (const [id, est] of Object.entries(pass.estimates)) estimates.set(id, est);
    // The second estimates' time is shared out among the cables estimated again.
    for (const id of pass.estimated_again) elapsed.set(id, elapsed.get(id)! + (performance.now() - tr) / pass.estimated_again.length);
    shared = new Map(pass.shared);
    confidence = pass.confidence;
    evidenceNames = pass.evidence_names;
  } finally {
    if (options.kept) options.kept.engine = engine;
    else engine.free();
  }
  const profile = takeProfile(deps.core, options);
  for (const c of targets) {
    const est = estimates.get(c.id);
    if (!est) {
      cables.push(failedCable(c, failures.get(c.id)));
      continue;
    }
    const polyline = curveInPhoto(est.polyline, toOriginal, plan.dPx);
    cables.push(
      estimatedCable(c, est, polyline, Boolean(photo.irregularity), elapsed.get(c.id) ?? 0, {
        // An irregular photo's curves cannot be vouched for, nor a failed cable's.
        confidence: est.status === 'failed' ? 0 : photo.irregularity ? Math.min(0.5, confidence[c.id]?.value ?? 0) : (confidence[c.id]?.value ?? 0),
        model: est.model,
        ...(est.algorithm !== options.algorithm ? { algorithm: est.algorithm } : {}),
        ...(shared.has(c.id) ? { shares_curve_with: shared.get(c.id) } : {}),
        ...(est.free_tail_from ? { free_tail_from_px: round3(applyAffine(toOriginal, est.free_tail_from)) } : {}),
      }),
    );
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
    refinements: JSON.parse(deps.core.refinement_flags(JSON.stringify(pipeline))) as Record<string, boolean>,
    pipeline,
    frame: { matrix: plan.toWorking, size: plan.size, px_per_d: pxPerD },
    timings_ms: stageTimings(preprocessMs, { orient: orientMs, ...frame.timings }, cablesMs, profile),
    notices,
  };
  const evidence = { names: evidenceNames, cables: Object.fromEntries(Object.entries(confidence).map(([id, v]) => [id, v.evidence])) };
  const out: EstimateOutput = { result, evidence, ...(profile ? { stageCalls: profile.calls } : {}) };
  // A copy: the worker transfers it, and a kept frame must stay whole.
  if (options.debug) out.debug = { plan, cables: debugCables, edges: frame.edges.slice() };
  return out;
}

/** Ranges an option override must lie in, whoever sets it (command line, app, caller). */
export const PARAM_RANGES: Record<keyof IterationSummary['params'], [number, number, string]> = {
  thr1: [1, 255, 'a colour distance per channel, 1–255'],
  thr2: [1, 20, 'a ratio of colour distances, 1–20'],
  thr3: [0.05, 20, 'an edge dilation in px/D units, 0.05–20'],
  ws_depth: [1, 64, 'a window depth in working pixels, 1–64'],
  ws_half_height: [1, 64, 'a window half-height in working pixels, 1–64'],
  mpc_max: [1, 1000, 'a count of consecutive misses, 1–1000'],
  mp_max: [1, 1000, 'a count of misses, 1–1000'],
};

/** Canny hysteresis thresholds are gradient magnitudes (L2, 3×3 Sobel of 8-bit colour):
 *  above 4·255·√2 ≈ 1443 nothing is an edge. */
export const CANNY_MAX = 1443;

/** Refuses option overrides outside their ranges, naming the option. */
export function checkOptions(options: Pick<EstimateOptions, 'params' | 'canny'>): void {
  for (const [k, v] of Object.entries(options.params ?? {})) {
    const range = PARAM_RANGES[k as keyof typeof PARAM_RANGES];
    if (!range) throw new ContractError(`params.${k}`, `is not a parameter (known: ${Object.keys(PARAM_RANGES).join(', ')})`);
    if (typeof v !== 'number' || !Number.isFinite(v) || v < range[0] || v > range[1]) throw new ContractError(`params.${k}`, `must be ${range[2]}, got ${String(v)}`);
  }
  if (options.canny) {
    const { low, high } = options.canny;
    if (!(Number.isFinite(low) && Number.isFinite(high) && low > 0 && low <= high && high <= CANNY_MAX))
      throw new ContractError('canny', `needs 0 < low ≤ high ≤ ${CANNY_MAX}, got ${low}, ${high}`);
  }
}

/** The core's initial parameters (wasm-core/src/params.rs), for partial overrides. */
export const round3v = (v: number) => Math.round(v * 1000) / 1000;
export const round3 = (p: Vec2): Vec2 => [round3v(p[0]), round3v(p[1])];
