// The page's handle on the engine worker: one request at a time, promises for answers,
// and cancel by terminating the worker (the engine runs synchronously inside it, so a
// message could not interrupt it) and starting a fresh one with the same photo.

import type { HarnessSpec } from '../contract/types.ts';
import { CancelledError, type EstimateOutput } from '../engine/driver.ts';
import type { FromWorker, ToWorker, WorkerOptions } from './protocol.ts';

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
  private photoBytes: Uint8Array | null = null;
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

  async decode(bytes: Uint8Array): Promise<DecodedPhoto> {
    this.photoBytes = bytes;
    // The worker gets a copy: the page keeps the bytes to save the session and to re-send after a cancel.
    const copy = bytes.slice();
    const m = await this.send({ type: 'decode', job: ++this.job, bytes: copy }, undefined, [copy.buffer]);
    if (m.type !== 'decoded') throw new EngineError('unexpected answer from the engine');
    return { width: m.width, height: m.height, orientation: m.orientation, rgba: m.rgba };
  }

  async estimate(spec: HarnessSpec, options: WorkerOptions, onProgress?: (p: Progress) => void): Promise<EstimateOutput> {
    const m = await this.send({ type: 'estimate', job: ++this.job, spec, options }, onProgress);
    if (m.type !== 'result') throw new EngineError('unexpected answer from the engine');
    return m.output;
  }

  /** Stops whatever runs now; its promise rejects with CancelledError. The photo is reloaded in a new worker. */
  async cancel(): Promise<void> {
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new CancelledError());
    this.pending.clear();
    this.start();
    if (this.photoBytes) {
      const copy = this.photoBytes.slice();
      await this.send({ type: 'decode', job: ++this.job, bytes: copy }, undefined, [copy.buffer]);
    }
  }
}
