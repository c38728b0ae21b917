// Free cables (issue 16; contract, "Free cables"): the driver's path for a spec with no
// connector. The photo is only scaled to the working px/D (no rotation: a free cable has no
// exit direction), the same per-image opencv.js work runs once, and the core follows each
// cable from its own start along its tangent (`pipeline::free`). Same result shape as a
// harness.

import type { CableResult, FreeSpec, ResultFile, Vec2 } from '../contract/types.ts';
import { checkFreeSpecAgainstImage, ContractError } from '../contract/validate.ts';
import { preparedOnce, prepareFrame } from './cvops.ts';
import { CancelledError, checkOptions, curveInPhoto, estimatedCable, failedCable, round3, round3v, stageTimings, takeProfile, type IterationDebug, errorMessage, MAX_WORKING_PIXELS, MIN_CABLE_PX, photoNotices, pipelineWithout, type EngineDeps, type EstimateOptions, type EstimateOutput, type Photo } from './driver.ts';
import { BEST_PIPELINE, DEFAULT_CANNY, initialParams } from './pipeline-options.generated.ts';
import { applyAffine, invertAffine, PX_PER_D_MAX, PX_PER_D_MIN, type FramePlan } from './preprocess.ts';

/** What the core returns for one free cable (`pipeline::CableEstimate`). */
interface CoreFreeEstimate {
  id: string;
  status: CableResult['status'];
  polyline: Vec2[];
  /** The tracked points of the returned iteration. */
  skeleton: Vec2[];
  iterations: (NonNullable<CableResult['history']>[number] & { debug?: IterationDebug })[];
  problems: string[];
  unsupported_share?: number;
  junctions?: number;
  end?: NonNullable<CableResult['end']>;
}

/** The working frame of a free-cable photo: the photo scaled so that D is `pxPerD` pixels. */
export function planFreeFrame(spec: FreeSpec, width: number, height: number, pxPerD: number): FramePlan {
  const dPx = spec.cable_diameter_px!;
  const s = pxPerD / dPx;
  const resized: Vec2 = [Math.max(2, Math.round(width * s)), Math.max(2, Math.round(height * s))];
  const [sx, sy] = [resized[0] / width, resized[1] / height];
  // Pixel centres, as cv.resize maps them (planFrame does the same).
  const toWorking: FramePlan['toWorking'] = [sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5];
  const pxPerMm = spec.mm_per_px ? pxPerD / (dPx * spec.mm_per_px) : pxPerD / dPx;
  return { resized, rotation: [1, 0, 0, 0, 1, 0], toWorking, size: resized, xConnector: 0, axisAligned: true, pxPerD, pxPerMm, dPx };
}

/** Estimates every cable of a free-cable spec not excluded. Bad input throws one readable error. */
export function estimateFreeCables(deps: EngineDeps, photo: Photo, spec: FreeSpec, options: EstimateOptions): EstimateOutput {
  const t0 = performance.now();
  const { pxPerD } = options;
  if (!(Number.isFinite(pxPerD) && pxPerD >= PX_PER_D_MIN && pxPerD <= PX_PER_D_MAX))
    throw new ContractError('px_per_d', `must be between ${PX_PER_D_MIN} and ${PX_PER_D_MAX}, got ${pxPerD}`);
  checkFreeSpecAgainstImage(spec, photo.width, photo.height);
  checkOptions(options);
  const pipeline = options.without?.length ? pipelineWithout(deps.core, options.without, options.pipeline) : (options.pipeline ?? BEST_PIPELINE);
  const excluded = new Set(spec.exclude ?? []);
  const targets = spec.cables.filter((c) => !excluded.has(c.id));
  if (targets.length === 0) throw new ContractError('exclude', `excludes all ${spec.cables.length} cables: there is nothing to estimate`);
  const plan = planFreeFrame(spec, photo.width, photo.height, pxPerD);
  if (!(plan.dPx >= MIN_CABLE_PX))
    throw new ContractError('cable_diameter_px', `${plan.dPx} px is under the ${MIN_CABLE_PX} px a cable needs to be followed`);
  if (plan.size[0] * plan.size[1] > MAX_WORKING_PIXELS)
    throw new ContractError('px_per_d', `${pxPerD} px/D with cables ${plan.dPx.toFixed(1)} px wide makes a ${plan.size[0]}×${plan.size[1]} working frame, over the ${MAX_WORKING_PIXELS / 1e6} megapixels allowed; lower px/D or check cable_diameter_px`);
  const notices = photoNotices(photo, targets, plan.dPx, pxPerD);
  if (!spec.mm_per_px) notices.push('the spec gives no mm_per_px: mm_per_px is reported as 1 (lengths in pixels)');

  const tPre = performance.now();
  const canny = options.canny ?? DEFAULT_CANNY;
  const frame = preparedOnce(options.prepared, 'free', () => prepareFrame(deps.cv, photo.rgb, photo.width, photo.height, plan, canny), plan, canny);
  const preprocessMs = performance.now() - tPre;
  const settings = {
    px_per_d: pxPerD,
    px_per_mm: plan.pxPerMm,
    algorithm: 'fwp',
    critique: options.critique,
    all_colors: spec.cables.map((c) => c.color_rgb),
    debug: options.debug === true,
    initial: options.params ? { ...initialParams(pxPerD), ...options.params } : null,
    pipeline,
  };
  const engine = new deps.core.Engine(frame.width, frame.height, frame.rgb, frame.edgeDist, frame.valid, 0, JSON.stringify(settings));
  const toOriginal = invertAffine(plan.toWorking);
  const quantise = (v: number) => Math.round(v * 1024) / 1024;
  const [sx, sy] = [plan.toWorking[0], plan.toWorking[4]];
  const estimates = new Map<string, CoreFreeEstimate>();
  const elapsed = new Map<string, number>();
  const failures = new Map<string, string>();
  const cables: CableResult[] = [];
  const debugCables: NonNullable<EstimateOutput['debug']>['cables'] = [];
  const tCables = performance.now();
  if (options.profile) deps.core.start_profile();
  try {
    targets.forEach((c, k) => {
      if (options.shouldCancel?.()) throw new CancelledError();
      const dir = c.start_dir ? [c.start_dir[0] * sx, c.start_dir[1] * sy] : undefined;
      const request = {
        id: c.id,
        color: c.color_rgb,
        start: applyAffine(plan.toWorking, c.start_px).map(quantise),
        start_dir: dir ? dir.map((v) => v / Math.hypot(dir[0]!, dir[1]!)) : null,
        start_on_border: c.start_on_border === true,
        length_px: c.length_mm !== undefined && spec.mm_per_px ? (c.length_mm / spec.mm_per_px) * sx : null,
        seed: k + 1,
      };
      const tc = performance.now();
      try {
        estimates.set(c.id, JSON.parse(engine.estimate_free_cable(JSON.stringify(request))) as CoreFreeEstimate);
      } catch (e) {
        failures.set(c.id, errorMessage(e));
      }
      elapsed.set(c.id, performance.now() - tc);
      options.onProgress?.({ done: k + 1, total: targets.length, id: c.id, status: estimates.get(c.id)?.status ?? 'failed', iterations: estimates.get(c.id)?.iterations.length ?? 0 });
    });
    // Two cables cannot lie on one path: tails run onto another cable are cut (`trim_shared_tails`).
    for (const [id, est] of Object.entries(JSON.parse(engine.finish_free_cables()) as Record<string, CoreFreeEstimate>)) estimates.set(id, est);
  } finally {
    engine.free();
  }
  const cablesMs = performance.now() - tCables;
  const profile = takeProfile(deps.core, options);
  for (const c of targets) {
    const est = estimates.get(c.id);
    if (!est) {
      cables.push(failedCable(c, failures.get(c.id)));
      continue;
    }
    if (options.debug) debugCables.push({ id: c.id, iterations: est.iterations.map((i) => i.debug!).filter(Boolean), skeleton_px: est.skeleton.map((p) => round3(applyAffine(toOriginal, p))) });
    const polyline = curveInPhoto(est.polyline, toOriginal, plan.dPx);
    cables.push(
      estimatedCable(c, est, polyline, Boolean(photo.irregularity), elapsed.get(c.id) ?? 0, {
        model: null,
        ...(est.status === 'failed' ? { error: "no pixel of the cable's colour within one diameter of start_px" } : {}),
      }),
    );
  }
  const result: ResultFile = {
    version: 1,
    image_size: [photo.width, photo.height],
    mm_per_px: spec.mm_per_px ?? 1,
    cables,
    elapsed_ms: round3v(performance.now() - t0),
    ...(spec.image ? { image: spec.image } : {}),
    algorithm: 'fwp',
    critique: options.critique,
    px_per_d: pxPerD,
    pipeline,
    frame: { matrix: plan.toWorking, size: plan.size, px_per_d: pxPerD },
    timings_ms: stageTimings(preprocessMs, frame.timings, cablesMs, profile),
    notices,
    free_cables: true,
  };
  const out: EstimateOutput = { result, evidence: { names: [], cables: {} }, ...(profile ? { stageCalls: profile.calls } : {}) };
  if (options.debug) out.debug = { plan, cables: debugCables, edges: frame.edges.slice() };
  return out;
}

