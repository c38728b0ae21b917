// Live mode (issue 17): the annotated harness followed frame after frame from a camera
// (getUserMedia) or a video file. Each frame on screen is captured, estimated in the worker
// with the previous frame's curves as priors (engine/live.ts), and drawn with its curves;
// the frame time and each cable's status show as it runs. Freeze stops on the frame on
// screen, which then is the photo: its result exports like any other, and Run estimates it
// again. The live log keeps every frame followed (time, statuses, curves) for export. The
// connector is followed too (engine/connector-track.ts): a harness slid on the bench keeps
// its curves, the status line says where the connector went, and a frozen frame keeps the
// corners where the connector was found (one undoable step). Without a complete annotation
// the camera or video is a preview: its frames are shown, not estimated, and Freeze keeps
// the one on screen as the photo to annotate (a bench with only a camera has no other).

import type { AnySpec, CableResult, HarnessSpec, Vec2 } from '../../contract/types.ts';
import type { ConnectorTrack } from '../../engine/connector-track.ts';
import type { FreeStarts } from '../../engine/start-track.ts';
import type { BenchLook } from '../../engine/occluders.ts';
import { parseJson, validateSpec } from '../../contract/validate.ts';
import { fromSpec, withLiveCorners } from '../annotation.ts';
import type { EstimateOutput } from '../../engine/driver.ts';
import { errorText, type App } from '../context.ts';
import { $ } from '../dom.ts';
import { download } from '../exports.ts';
import { readEstimateSettings, workerOptions } from './estimate-settings.ts';

interface LoggedFrame {
  /** The frame's time in the video (camera: since live mode started), s. */
  media_time_s: number;
  /** When its result was on screen, ms since live mode started. */
  at_ms: number;
  /** From capture to result, ms. */
  elapsed_ms: number;
  /** Of which the engine's estimation in the worker (the result's `elapsed_ms`), ms. */
  engine_ms: number;
  /** Cables estimated again with the critique in this frame. */
  lost: string[];
  /** The connector's shift from the first frame, px, and whether this frame found it. */
  connector_shift_px: Vec2 | null;
  connector_found: boolean | null;
  cables: Pick<CableResult, 'id' | 'status' | 'polyline' | 'start_hidden' | 'occluded'>[];
}

export function installLive(app: App): void {
  const { state } = app;
  const video = $<HTMLVideoElement>('live-video');
  const status = $('live-status');
  let running = false;
  let spec: AnySpec | null = null;
  let previous: CableResult[] | null = null;
  let connector: ConnectorTrack | null = null;
  /** Free cables' starts followed (`start-track.ts`). */
  let starts: FreeStarts | null = null;
  /** The first frame's bench (`occluder_check`). */
  let bench: BenchLook | null = null;
  /** The spec the last frame was estimated with (its corners where the connector was found). */
  let tracked: AnySpec | null = null;
  let log: LoggedFrame[] = [];
  let started = 0;
  let camera: MediaStream | null = null;
  let sourceName = 'live';

  const setRunning = (on: boolean) => {
    running = on;
    $<HTMLButtonElement>('live-freeze').disabled = !on;
    $<HTMLButtonElement>('run').disabled = on;
    if (on) $<HTMLButtonElement>('live-log').disabled = true;
  };

  /** Captures a frame as RGBA at its own size, on one canvas kept while the size stays:
   *  the frame held when it was presented (its pixels and its time belong together), else
   *  the one on screen now. */
  let canvas: OffscreenCanvasRenderingContext2D | null = null;
  const capture = (source: VideoFrame | HTMLVideoElement): ImageData => {
    const [w, h] = source instanceof HTMLVideoElement ? [source.videoWidth, source.videoHeight] : [source.displayWidth, source.displayHeight];
    if (canvas?.canvas.width !== w || canvas.canvas.height !== h) canvas = new OffscreenCanvas(w, h).getContext('2d', { willReadFrequently: true })!;
    canvas.drawImage(source, 0, 0, w, h);
    return canvas.getImageData(0, 0, w, h);
  };

  /** A frame is being estimated: the video's end then waits for its result. */
  let inFlight = false;
  const step = async (presentedAt: number) => {
    if (!running) return;
    inFlight = true;
    const t0 = performance.now();
    // The frame presented last, with its own time: under load the video moves on between
    // the frame callback and this step, and a frame captured now would be a later one than
    // its label says (a harness slid 2 px per frame was scored against the wrong truth).
    const held = newest;
    newest = null;
    const mediaTime = held?.mediaTime ?? presentedAt;
    lastMediaTime = Math.max(lastMediaTime, mediaTime);
    let image: ImageData;
    try {
      image = capture(held?.frame ?? video);
    } finally {
      held?.frame.close();
    }
    if (!spec) return preview(image);
    try {
      const frame = { width: image.width, height: image.height, orientation: 1, rgba: image.data };
      const answer = await app.engine.track(frame, spec, workerOptions(readEstimateSettings()), previous, connector, starts, bench);
      const { output, lost } = answer;
      const elapsed = performance.now() - t0;
      previous = output.result.cables;
      connector = answer.connector;
      starts = answer.starts;
      bench = answer.bench;
      tracked = answer.spec;
      log.push({
        media_time_s: mediaTime,
        at_ms: performance.now() - started,
        elapsed_ms: elapsed,
        engine_ms: output.result.elapsed_ms,
        lost,
        connector_shift_px: connector?.shift ?? null,
        connector_found: connector?.found ?? null,
        cables: output.result.cables.map(({ id, status, polyline, start_hidden, occluded }) => ({ id, status, polyline, ...(start_hidden ? { start_hidden } : {}), ...(occluded ? { occluded } : {}) })),
      });
      // The next frame goes to the worker before this one is drawn: the two overlap.
      inFlight = false;
      shown = shown.then(() => show(image, output, lost, elapsed));
      if (freezePending) return void (await freeze());
      next();
      await shown;
    } catch (e) {
      app.say(`live: ${errorText(e)}`, 'error');
      inFlight = false;
      if (freezePending) return void (await freeze());
      return stop();
    }
  };

  /** The last frame shown, once drawn (Freeze waits for it). */
  let shown: Promise<void> = Promise.resolve();
  /** Frames shown by the preview (no annotation: nothing estimated). */
  let previewed = 0;
  const preview = async (image: ImageData) => {
    inFlight = false;
    previewed++;
    shown = shown.then(async () => {
      await showFrame(image, null);
      status.textContent = `live preview: ${previewed} frames of ${image.width} × ${image.height}, nothing estimated (no annotation yet): Freeze keeps the frame on screen to annotate, then live mode follows it`;
      $('result-summary').textContent = '';
    });
    if (freezePending) return void (await freeze());
    next();
    await shown;
  };
  /** Draws `image` as the photo, with its curves (`output`; null in the preview). */
  const showFrame = async (image: ImageData, output: EstimateOutput | null) => {
    const bitmap = await createImageBitmap(image);
    const first = !state.photo || state.photo.width !== image.width || state.photo.height !== image.height;
    state.photo?.bitmap.close();
    state.photo = { width: image.width, height: image.height, orientation: 1, rgba: image.data, name: `${sourceName}.frame.png`, bytes: new Uint8Array(0), bitmap };
    state.output = output;
    state.outputSpec = output ? (tracked ?? spec) : null;
    state.liveCorners = output ? movedCorners() : null;
    state.liveStarts = output ? starts : null;
    if (first) app.fit();
    // The frame is the photo now: the hint for an empty canvas goes.
    $('drop-hint').hidden = true;
    app.redraw();
    app.renderPanel();
  };
  const show = async (image: ImageData, output: EstimateOutput, lost: string[], elapsed: number) => {
    await showFrame(image, output);
    const span = (performance.now() - started) / 1000;
    const ok = output.result.cables.filter((c) => c.status === 'ok').length;
    status.textContent = `live: ${log.length} frames in ${span.toFixed(1)} s (${(log.length / span).toFixed(1)} frames/s), this one ${elapsed.toFixed(0)} ms; ${ok} / ${output.result.cables.length} cables ok${lost.length ? `; estimated again: ${lost.join(', ')}` : ''}${connectorNote()}${startsNote()}${hiddenNote(output)}${occludedNote(output)}`;
    $('result-summary').textContent = `${ok} / ${output.result.cables.length} cables ok`;
  };

  /** The last frame's corners when the connector was found away from its annotated place. */
  const movedCorners = (): [Vec2, Vec2] | null =>
    tracked && tracked !== spec && 'connector' in tracked && tracked.connector ? [tracked.connector.first_corner, tracked.connector.second_corner] : null;

  /** Free cables whose end this frame did not find, for the status line. */
  const startsNote = (): string => {
    const missed = Object.entries(starts ?? {}).filter(([, s]) => !s.found).map(([id]) => id);
    return missed.length ? `; start not found: ${missed.join(', ')} (last place kept)` : '';
  };

  /** Cables whose start this frame did not show as annotated (`start_visibility`). */
  const hiddenNote = (output: EstimateOutput): string => {
    const hidden = output.result.cables.filter((c) => c.start_hidden).map((c) => c.id);
    return hidden.length ? `; start hidden (covered?), not ok: ${hidden.join(', ')}` : '';
  };

  /** Cables whose curve runs under something new on the bench (`occluder_check`). */
  const occludedNote = (output: EstimateOutput): string => {
    const occluded = output.result.cables.filter((c) => c.occluded).map((c) => c.id);
    return occluded.length ? `; under something new on the bench (a hand?), not ok: ${occluded.join(', ')}` : '';
  };

  /** Where the connector is, for the status line: nothing while it stays put. */
  const connectorNote = (): string => {
    if (!connector) return '';
    if (!connector.found) return '; connector not found (its last place kept)';
    const [dx, dy] = connector.shift;
    return Math.hypot(dx, dy) >= 0.5 ? `; connector moved by ${dx.toFixed(0)}, ${dy.toFixed(0)} px` : '';
  };

  let lastMediaTime = -1;
  // The newest frame presented (requestVideoFrameCallback, every frame while live), so a
  // frame is followed once, labelled with its own time.
  let presented = -1;
  let waiting: ((mediaTime: number) => void) | null = null;
  /** The frame of the last callback, held (not copied) until a step takes it or a newer one
   *  replaces it; null where the browser cannot make a VideoFrame of a video element. */
  let newest: { frame: VideoFrame; mediaTime: number } | null = null;
  const hold = (mediaTime: number) => {
    newest?.frame.close();
    newest = null;
    if (typeof VideoFrame === 'undefined') return;
    try {
      newest = { frame: new VideoFrame(video), mediaTime };
    } catch {
      // Not decodable into a frame right now (e.g. the source just changed): captured at the step.
    }
  };
  const watch = () =>
    video.requestVideoFrameCallback((_now, meta) => {
      presented = camera ? (performance.now() - started) / 1000 : meta.mediaTime;
      if (running) hold(presented);
      const w = waiting;
      waiting = null;
      w?.(presented);
      if (running) watch();
    });
  const next = () => {
    if (!running) return;
    if (video.ended) return void stop();
    const at = (mediaTime: number) => {
      lastMediaTime = mediaTime;
      void step(mediaTime);
    };
    // A frame newer than the last one followed is on screen already: at once (after the page
    // has painted); else the next one presented. Frames shown meanwhile are skipped.
    if (presented > lastMediaTime) {
      const t = presented;
      setTimeout(() => at(t), 0);
    } else waiting = at;
  };

  /** Starts on the source `attach` sets: live mode when the annotation is complete, else a
   *  preview. */
  const start = async (name: string, attach: () => void) => {
    if (running) return app.say('live mode is running: Freeze it first', 'error');
    // No complete annotation: a preview, to freeze a frame and annotate it.
    const current = app.currentSpec({ quiet: true });
    attach();
    spec = current;
    previewed = 0;
    sourceName = name.replace(/\.[^.]+$/, '');
    previous = null;
    connector = null;
    starts = null;
    bench = null;
    tracked = null;
    log = [];
    lastMediaTime = -1;
    presented = -1;
    waiting = null;
    newest?.frame.close();
    newest = null;
    setRunning(true);
    app.setExportsEnabled(false);
    status.textContent = current ? 'live: starting…' : 'live preview: starting…';
    await app.engine.ready;
    started = performance.now();
    watch();
    try {
      await video.play();
    } catch (e) {
      // The element's error event says why when the file itself is at fault.
      if (!video.error) app.say(`live: the video could not be played (${errorText(e)})`, 'error');
      return stop();
    }
    next();
  };

  /** Stops on the frame on screen; it stays the photo, with its result. A frame still being
   *  estimated is waited for, so that the worker's photo is the one on screen. */
  let freezePending = false;
  async function stop(): Promise<void> {
    if (!running) return;
    setRunning(false);
    video.pause();
    newest?.frame.close();
    newest = null;
    camera?.getTracks().forEach((t) => t.stop());
    camera = null;
    if (inFlight) freezePending = true;
    else await freeze();
  }

  /** The frozen frame as PNG bytes, so that the session keeps it like an opened photo. */
  async function pngOf(bitmap: ImageBitmap): Promise<Uint8Array> {
    const off = new OffscreenCanvas(bitmap.width, bitmap.height);
    off.getContext('2d')!.drawImage(bitmap, 0, 0);
    return new Uint8Array(await (await off.convertToBlob({ type: 'image/png' })).arrayBuffer());
  }

  async function freeze(): Promise<void> {
    freezePending = false;
    await shown;
    $<HTMLButtonElement>('live-log').disabled = log.length === 0;
    const photo = state.photo;
    if (!spec && previewed > 0 && photo) {
      // The preview's frame becomes the photo, in the worker too (for colour picks and Run).
      await app.engine.adopt(photo);
      photo.bytes = await pngOf(photo.bitmap);
      app.setExportsEnabled(false);
      status.textContent = `live preview: frozen on a frame of ${photo.width} × ${photo.height}: annotate it, then Camera or Video… follows the harness`;
      app.persist();
      return;
    }
    // No frame followed (the source failed): the photo and result on screen stay as they were.
    if (log.length === 0 || !photo) {
      app.setExportsEnabled(state.output !== null);
      status.textContent = 'live: stopped before any frame was followed';
      return;
    }
    photo.bytes = await pngOf(photo.bitmap);
    // The frozen frame's annotation: the corners where the connector was found, so that Run
    // and the exports use them (undo puts the annotated ones back).
    // So with free cables' starts, where the frame found them.
    const [corners, moved] = [movedCorners(), starts];
    state.liveCorners = null;
    state.liveStarts = null;
    const startsMoved = moved && app.history.state.cables.some((c) => moved[c.id] && (moved[c.id]!.start_px[0] !== c.start_px?.[0] || moved[c.id]!.start_px[1] !== c.start_px?.[1]));
    if (corners || startsMoved) app.history.apply((a) => withLiveCorners(a, corners, moved));
    app.setExportsEnabled(state.output !== null);
    status.textContent += ' — frozen';
    app.persist();
  }

  const startVideo = (url: string, name: string) =>
    start(name, () => {
      video.srcObject = null;
      video.src = url;
    });

  // The camera to use, where there is more than one (a bench camera beside a laptop's own).
  // Their names come from the browser (as text), once the page has been let use a camera.
  const cameras = $<HTMLSelectElement>('live-camera-device');
  const listCameras = async () => {
    const all = await navigator.mediaDevices?.enumerateDevices?.().catch(() => []);
    const found = (all ?? []).filter((d) => d.kind === 'videoinput' && d.deviceId);
    const chosen = cameras.value;
    cameras.replaceChildren(new Option('default camera', ''), ...found.map((d, i) => new Option(d.label || `camera ${i + 1}`, d.deviceId)));
    cameras.value = found.some((d) => d.deviceId === chosen) ? chosen : '';
    cameras.hidden = found.length < 2;
  };
  void listCameras();
  navigator.mediaDevices?.addEventListener?.('devicechange', () => void listCameras());

  $('live-camera').addEventListener('click', async () => {
    if (running) return app.say('live mode is running: Freeze it first', 'error');
    let stream: MediaStream;
    try {
      const device = cameras.value ? { deviceId: { exact: cameras.value } } : {};
      stream = await navigator.mediaDevices.getUserMedia({ video: { ...device, width: { ideal: 1280 }, height: { ideal: 720 } }, audio: false });
    } catch (e) {
      return app.say(`camera: ${errorText(e)} (allow the camera for this page, or open a video instead)`, 'error');
    }
    // Now named; the list shows the camera in use.
    await listCameras();
    const inUse = stream.getVideoTracks()[0]?.getSettings().deviceId;
    if (inUse && [...cameras.options].some((o) => o.value === inUse)) cameras.value = inUse;
    await start('camera', () => {
      camera = stream;
      video.removeAttribute('src');
      video.srcObject = stream;
    });
  });
  $<HTMLInputElement>('video-input').addEventListener('change', async (ev) => {
    const input = ev.target as HTMLInputElement;
    const f = input.files?.[0];
    input.value = '';
    if (!f) return;
    if (f.type && !f.type.startsWith('video/')) return app.say(`${f.name}: not a video (${f.type})`, 'error');
    await startVideo(URL.createObjectURL(f), f.name);
  });
  $('live-demo').addEventListener('click', async () => {
    if (running) return app.say('live mode is running: Freeze it first', 'error');
    try {
      const base = import.meta.env.BASE_URL;
      const res = await fetch(`${base}samples/live-demo.harness.json`);
      if (!res.ok) throw new Error('the bundled live demo is missing from this site');
      const demo = validateSpec(parseJson(await res.text(), 'live-demo.harness.json')) as HarnessSpec;
      app.history.replace(fromSpec(demo));
      await startVideo(`${base}samples/live-demo.webm`, 'live-demo.webm');
    } catch (e) {
      app.say(`live demo: ${errorText(e)}`, 'error');
    }
  });
  $('live-freeze').addEventListener('click', () => void stop());
  $('live-log').addEventListener('click', () => {
    const span = log.length > 1 ? (log[log.length - 1]!.at_ms - log[0]!.at_ms) / 1000 : 0;
    const framesPerSecond = span > 0 ? (log.length - 1) / span : 0;
    download(`${sourceName}.live.json`, JSON.stringify({ version: 1, spec, frames_per_second: framesPerSecond, frames: log }, null, 1) + '\n', 'application/json');
  });
  // After the last frame no frame callback comes: the end itself stops live mode.
  video.addEventListener('ended', () => {
    if (running) void stop();
  });
  video.addEventListener('error', () => {
    app.say(`live: the video could not be played (${video.error?.message || 'unsupported format'})`, 'error');
    void stop();
  });
}
