// The estimation settings of the panel (algorithm, critique, px/D, Advanced: thresholds,
// Canny, the paper's method) read from and written to their inputs, and turned into the
// worker's options with the same ranges as the command line's.

import { ContractError } from '../../contract/validate.ts';
import { checkOptions } from '../../engine/driver.ts';
import { DEFAULT_CANNY, initialParams, PAPER_PIPELINE } from '../../engine/pipeline-options.generated.ts';
import { PX_PER_D_MAX, PX_PER_D_MIN } from '../../engine/preprocess.ts';
import { $ } from '../dom.ts';
import type { WorkerOptions } from '../protocol.ts';

export interface EstimateSettings {
  algorithm: 'bwp' | 'fwp';
  critique: boolean;
  pxPerD: number;
  thr1: number;
  thr2: number;
  thr3: number;
  cannyLow: number;
  cannyHigh: number;
  /** The paper's method instead of the full pipeline. */
  paper: boolean;
}

/** The thresholds' initial values come from the engine's defaults, written once there. */
const INITIAL = initialParams(4);
export const DEFAULT_ESTIMATE_SETTINGS: Partial<EstimateSettings> = {
  thr1: INITIAL.thr1,
  thr2: INITIAL.thr2,
  thr3: INITIAL.thr3,
  cannyLow: DEFAULT_CANNY.low,
  cannyHigh: DEFAULT_CANNY.high,
};

export function readEstimateSettings(): EstimateSettings {
  const num = (id: string) => Number($<HTMLInputElement>(id).value);
  return {
    algorithm: $<HTMLSelectElement>('algorithm').value as 'bwp' | 'fwp',
    critique: $<HTMLInputElement>('critique').checked,
    pxPerD: num('px-per-d'),
    thr1: num('thr1'),
    thr2: num('thr2'),
    thr3: num('thr3'),
    cannyLow: num('canny-low'),
    cannyHigh: num('canny-high'),
    paper: $<HTMLInputElement>('paper').checked,
  };
}

export function writeEstimateSettings(s: Partial<EstimateSettings>): void {
  const set = (id: string, v: unknown) => v !== undefined && ($<HTMLInputElement>(id).value = String(v));
  set('algorithm', s.algorithm);
  if (s.critique !== undefined) $<HTMLInputElement>('critique').checked = s.critique;
  set('px-per-d', s.pxPerD);
  set('thr1', s.thr1);
  set('thr2', s.thr2);
  set('thr3', s.thr3);
  set('canny-low', s.cannyLow);
  set('canny-high', s.cannyHigh);
  if (s.paper !== undefined) $<HTMLInputElement>('paper').checked = s.paper;
}

/** The worker's options; only what differs from the defaults is sent, so a default run
 *  equals the command line's. Out-of-range values throw a ContractError naming them. */
export function workerOptions(s: EstimateSettings): WorkerOptions {
  if (!(Number.isInteger(s.pxPerD) && s.pxPerD >= PX_PER_D_MIN && s.pxPerD <= PX_PER_D_MAX))
    throw new ContractError('px/D', `must be an integer from ${PX_PER_D_MIN} to ${PX_PER_D_MAX}, got ${s.pxPerD}`);
  const initial = initialParams(s.pxPerD);
  const params = s.thr1 !== initial.thr1 || s.thr2 !== initial.thr2 || s.thr3 !== initial.thr3 ? { params: { thr1: s.thr1, thr2: s.thr2, thr3: s.thr3 } } : {};
  const canny = s.cannyLow !== DEFAULT_CANNY.low || s.cannyHigh !== DEFAULT_CANNY.high ? { canny: { low: s.cannyLow, high: s.cannyHigh } } : {};
  checkOptions({ ...params, ...canny }); // the same ranges as the command line's
  return {
    algorithm: s.algorithm,
    critique: s.critique,
    pxPerD: s.pxPerD,
    debug: true,
    ...params,
    ...canny,
    ...(s.paper ? { pipeline: PAPER_PIPELINE } : {}),
  };
}
