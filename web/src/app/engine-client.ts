// The page's handle on the engine worker: one request at a time, promises for answers,
// and an AbortSignal per estimation. Aborting terminates the worker (the engine runs
// synchronously inside it, so a message could not interrupt it) and starts a fresh one
// that adopts the photo already decoded, without decoding it again.

import type { AnySpec, CableResult } from '../contract/types.ts';
import { CancelledError, type EstimateOutput } from '../engine/driver.ts';
import type { FromWorker, ToWorker, WorkerOptions } from './protocol.ts';
import type { ConnectorTrack } from '../engine/connector-track.ts';
import type { FreeStarts } from '../engine/start-track.ts';
import type { BenchLook } from '../engine/occluders.ts';

export interface DecodedPhoto {
  width: number;
  height: number;
  orientation: number;
  rgba: Uint8ClampedArray;
}

export type Progress = Extract<FromWorker, { type: 'progress' } | { type: 'iteration' }>;

export class EngineError extends Error {
  constructor(
    message: string,
    readonly field?: string,
  ) {
    super(message);
  }
}

export class EngineClient {
  private worker!: Worker;
  private job = 0;
  private pending = new Map<number, { resolve: (m: FromWorker) => void; reject: (e: Error) => void; onProgress?: (p: Progress) => void }>();
  /** The photo the worker holds, as decoded, to hand to a fresh worker. */
  private photo: DecodedPhoto | null = null;
  /** Resolves when the worker has loaded the WASM core and opencv.js. */
  ready!: Promise<void>;

  constructor(private readonly makeWorker: () => Worker) {
    this.start();
  }

  private start(): void {
    this.worker = this.makeWorker();
    let markReady!: () => void;
    let failReady!: (e: Error) => void;
    this.ready = new Promise((res, rej) => ((markReady = res), (failReady = rej)));
    this.ready.catch(() => {});
    this.worker.onmessage = (ev: MessageEvent<FromWorker>) => {
      const m = ev.data;
      if (m.type === 'ready') return markReady();
      if (m.type === 'error' && m.job === -1) return failReady(new EngineError(m.message));
      const p = this.pending.get(m.job);
      if (!p) return;
      if (m.type === 'progress' || m.type === 'iteration') return p.onProgress?.(m);
      this.pending.delete(m.job);
      if (m.type === 'error') p.reject(new EngineError(m.message, m.field));
      else p.resolve(m);
    };
    this.worker.onerror = (ev) => {
      ev.preventDefault();
      const err = new EngineError(`the engine worker failed: ${ev.message || 'unknown error'}`);
      failReady(err);
      for (const p of this.pending.values()) p.reject(err);
      this.pending.clear();
    };
  }

  private send(msg: ToWorker, onProgress?: (p: Progress) => void, transfer: Transferable[] = []): Promise<FromWorker> {
    return new Promise((resolve, reject) => {
      this.pending.set(msg.job, { resolve, reject, ...(onProgress ? { onProgress } : {}) });
      this.worker.postMessage(msg, transfer);
    });
  }

  /** Decodes a photo in the worker, which keeps it for estimation (and keeps the one before
   *  when this one fails to decode). */
  async decode(bytes: Uint8Array): Promise<DecodedPhoto> {
    // The worker gets a copy: the page keeps the bytes to save the session.
    const copy = bytes.slice();
    const m = await this.send({ type: 'decode', job: ++this.job, bytes: copy }, undefined, [copy.buffer]);
    if (m.type !== 'decoded') throw new EngineError('unexpected answer from the engine');
    this.photo = { width: m.width, height: m.height, orientation: m.orientation, rgba: m.rgba };
    return this.photo;
  }

  /** Estimates the worker's photo; `signal` aborts it (the promise rejects with CancelledError). */
  async estimate(spec: AnySpec, options: WorkerOptions, onProgress?: (p: Progress) => void, signal?: AbortSignal): Promise<EstimateOutput> {
    if (signal?.aborted) throw new CancelledError();
    const abort = () => this.restart();
    signal?.addEventListener('abort', abort, { once: true });
    try {
      const m = await this.send({ type: 'estimate', job: ++this.job, spec, options }, onProgress);
      if (m.type !== 'result') throw new EngineError('unexpected answer from the engine');
      return m.output;
    } finally {
      signal?.removeEventListener('abort', abort);
    }
  }

  /** Live mode: estimates one frame with the previous frame's curves as priors and the
   *  connector, or free cables' starts, followed from the last frame (`connector`, `starts`,
   *  null on the first), and the curves checked against the first frame's bench (`bench`); the worker then holds this frame as its photo (what Freeze keeps). */
  async track(
    frame: DecodedPhoto,
    spec: AnySpec,
    options: WorkerOptions,
    previous: CableResult[] | null,
    connector: ConnectorTrack | null,
    starts: FreeStarts | null = null,
    bench: BenchLook | null = null,
  ): Promise<{ output: EstimateOutput; lost: string[]; connector: ConnectorTrack | null; starts: FreeStarts | null; bench: BenchLook | null; spec: AnySpec }> {
    const rgba = frame.rgba.slice();
    const m = await this.send({ type: 'track', job: ++this.job, width: frame.width, height: frame.height, rgba, spec, options, previous, connector, starts, bench }, undefined, [rgba.buffer]);
    if (m.type !== 'tracked') throw new EngineError('unexpected answer from the engine');
    this.photo = frame;
    return { output: m.output, lost: m.lost, connector: m.connector, starts: m.starts, bench: m.bench, spec: m.spec };
  }

  /** Hands `frame` to the worker as its photo (live mode's preview: the frame Freeze keeps,
   *  to annotate and estimate). */
  async adopt(frame: DecodedPhoto): Promise<void> {
    const rgba = frame.rgba.slice();
    const { width, height, orientation } = frame;
    const m = await this.send({ type: 'adopt', job: ++this.job, width, height, orientation, rgba }, undefined, [rgba.buffer]);
    if (m.type !== 'adopted') throw new EngineError('unexpected answer from the engine');
    this.photo = frame;
  }

  /** Stops the worker and whatever it runs (CancelledError for each), and starts a fresh one
   *  holding the same decoded photo. */
  private restart(): void {
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new CancelledError());
    this.pending.clear();
    this.start();
    if (this.photo) {
      const { width, height, orientation } = this.photo;
      const rgba = this.photo.rgba.slice();
      this.send({ type: 'adopt', job: ++this.job, width, height, orientation, rgba }, undefined, [rgba.buffer]).catch(() => {});
    }
  }
}
