// Messages between the page and the engine worker.

import type { AnySpec, CableResult } from '../contract/types.ts';
import type { EstimateOptions, EstimateOutput } from '../engine/driver.ts';
import type { ConnectorTrack } from '../engine/connector-track.ts';
import type { FreeStarts } from '../engine/start-track.ts';
import type { BenchLook } from '../engine/occluders.ts';

export type WorkerOptions = Omit<EstimateOptions, 'onProgress' | 'onIteration' | 'shouldCancel'>;

export type ToWorker =
  /** Decodes a photo (EXIF orientation applied, in WASM: the same pixels as the command line) and keeps it for estimation. */
  | { type: 'decode'; job: number; bytes: Uint8Array }
  /** A photo decoded before (by a worker since stopped): taken as it is, not decoded again. */
  | { type: 'adopt'; job: number; width: number; height: number; orientation: number; rgba: Uint8ClampedArray }
  /** Either kind of spec: a harness, or free cables (no connector). */
  | { type: 'estimate'; job: number; spec: AnySpec; options: WorkerOptions }
  /** Live mode: one video frame (RGBA), estimated with the previous frame's curves as priors (engine/live.ts). */
  | { type: 'track'; job: number; width: number; height: number; rgba: Uint8ClampedArray; spec: AnySpec; options: WorkerOptions; previous: CableResult[] | null; connector: ConnectorTrack | null; starts: FreeStarts | null; bench: BenchLook | null };

export type FromWorker =
  | { type: 'ready' }
  | { type: 'decoded'; job: number; width: number; height: number; orientation: number; rgba: Uint8ClampedArray }
  | { type: 'adopted'; job: number }
  | { type: 'progress'; job: number; done: number; total: number; id: string; status: string; iterations: number }
  /** A critique iteration of cable number `index` (0-based) has ended. */
  | { type: 'iteration'; job: number; index: number; total: number; id: string; iteration: number; problem: string; action: string }
  | { type: 'result'; job: number; output: EstimateOutput }
  | { type: 'tracked'; job: number; output: EstimateOutput; lost: string[]; connector: ConnectorTrack | null; starts: FreeStarts | null; bench: BenchLook | null; spec: AnySpec }
  | { type: 'error'; job: number; message: string; field?: string };
