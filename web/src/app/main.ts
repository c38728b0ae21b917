// The UI: wires the DOM to the annotation history, the viewport, the overlay renderer
// and the engine worker. State lives in those modules; this file only reacts to events.

import type { HarnessSpec, Vec2 } from '../contract/types.ts';
import { ContractError, parseJson, validateHarnessSpec } from '../contract/validate.ts';
import type { EstimateOutput } from '../engine/driver.ts';
import { CancelledError, NO_REFINEMENTS, errorMessage } from '../engine/driver.ts';
import {
  AnnotationHistory,
  addCable,
  displayedStarts,
  EMPTY_ANNOTATION,
  flipExitSide,
  fromSpec,
  moveCable,
  moveCorner,
  overrideStart,
  placeCorner,
  removeCable,
  resetStart,
  setDiameter,
  setWidth,
  toSpec,
  updateCable,
  type Annotation,
} from './annotation.ts';
import { $, dropZone } from './dom.ts';
import { EngineClient, type DecodedPhoto } from './engine-client.ts';
import { cableDetails, cableRow, hex } from './features/cable-table.ts';
import { DEFAULT_ESTIMATE_SETTINGS, readEstimateSettings, workerOptions, writeEstimateSettings, type EstimateSettings } from './features/estimate-settings.ts';
import { download, resultCsv, resultJson } from './exports.ts';
import { DEFAULT_LAYERS, drawScene, HANDLE, LayerCache, type Layers } from './overlay.ts';
import type { WorkerOptions } from './protocol.ts';
import { deleteSpec, listSpecs, loadSession, loadSpec, saveSession, saveSpec } from './storage.ts';
import { fitToView, imageToScreen, medianColor, pan, pixelUnder, screenToImage, zoomAt, type Viewport } from './viewport.ts';

/** Files above this size are refused before reading (a 50-megapixel JPEG is far smaller). */
const MAX_FILE_BYTES = 200 * 1024 * 1024;

const canvas = $<HTMLCanvasElement>('view');
const stage = $<HTMLElement>('stage');
const ctx = canvas.getContext('2d')!;

const history = new AnnotationHistory(EMPTY_ANNOTATION);
const engine = new EngineClient(() => new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' }));
const cache = new LayerCache();

interface PhotoState extends DecodedPhoto {
  name: string;
  bytes: Uint8Array;
  bitmap: ImageBitmap;
}

let photo: PhotoState | null = null;
let view: Viewport = { scale: 1, offsetX: 0, offsetY: 0 };
let output: EstimateOutput | null = null;
let outputSpec: HarnessSpec | null = null;
let selected: string | null = null;
let layers: Layers = { ...DEFAULT_LAYERS };
let mode: 'idle' | 'corners' | 'pick' = 'idle';
let pickTarget: string | null = null;
let running = false;
/** Aborts the estimation that runs now (the Cancel button). */
let runAbort: AbortController | null = null;

// ---- messages ------------------------------------------------------------------------

function say(text: string, kind: 'info' | 'error' = 'info'): void {
  const m = $('message');
  m.textContent = text;
  m.className = `message ${text ? kind : ''}`;
}

const errorText = (e: unknown) => (e instanceof ContractError ? `${e.field}: ${e.reason}` : errorMessage(e));

// ---- rendering -------------------------------------------------------------------------

let frameRequested = false;
function redraw(): void {
  // The current view transform, for tests and tools that click image pixels (set at once, not at the next frame).
  canvas.dataset.view = JSON.stringify(view);
  if (frameRequested) return;
  frameRequested = true;
  requestAnimationFrame(() => {
    frameRequested = false;
    const dpr = window.devicePixelRatio || 1;
    const w = stage.clientWidth;
    const h = stage.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    drawScene(ctx, view, scene(), cache, [w, h]);
    $('zoom-level').textContent = `zoom ${(view.scale * 100).toFixed(view.scale < 0.1 ? 1 : 0)} %`;
  });
}

function scene() {
  const a = history.state;
  return {
    image: photo?.bitmap ?? null,
    imageSize: (photo ? [photo.width, photo.height] : [0, 0]) as Vec2,
    annotation: a,
    starts: displayedStarts(a),
    output,
    selected,
    layers,
  };
}

function fit(): void {
  if (!photo) return;
  view = fitToView(photo.width, photo.height, stage.clientWidth, stage.clientHeight);
  redraw();
}

// ---- the panel ---------------------------------------------------------------------------


function renderPanel(a: Annotation): void {
  const width = $<HTMLInputElement>('width-mm');
  const diameter = $<HTMLInputElement>('diameter-mm');
  if (document.activeElement !== width) width.value = String(a.width_mm);
  if (document.activeElement !== diameter) diameter.value = String(a.cable_diameter_mm);
  const f = a.first_corner;
  const s = a.second_corner;
  $('corners-readout').textContent =
    `first corner ${f ? `(${f[0].toFixed(0)}, ${f[1].toFixed(0)})` : '—'}, second ${s ? `(${s[0].toFixed(0)}, ${s[1].toFixed(0)})` : '—'}; exit side: ${a.exit_side}`;
  ($<HTMLButtonElement>('undo')).disabled = !history.canUndo;
  ($<HTMLButtonElement>('redo')).disabled = !history.canRedo;

  const tbody = $('cable-rows');
  const focused = document.activeElement as HTMLElement | null;
  const focusKey = focused?.dataset.key;
  tbody.replaceChildren(
    ...a.cables.map((c, index) =>
      cableRow(c, index, {
        result: output?.result.cables.find((r) => r.id === c.id),
        selected: c.id === selected,
        picking: pickTarget === c.id,
        select: () => select(selected === c.id ? null : c.id),
        edit: (change) => history.apply(updateCable(c.id, change)),
        remove: () => history.apply(removeCable(c.id)),
        move: (from) => history.apply(moveCable(from, index)),
        pick: () => {
          if (!photo) return say('open a photo first to pick colours on it', 'error');
          pickTarget = pickTarget === c.id ? null : c.id;
          setMode(pickTarget ? 'pick' : 'idle');
          renderPanel(history.state);
        },
        refuse: (message) => say(message, 'error'),
      }),
    ),
  );
  if (focusKey) [...tbody.querySelectorAll<HTMLElement>('[data-key]')].find((e) => e.dataset.key === focusKey)?.focus();
  renderDetails();
}

function renderDetails(): void {
  const details = $('details');
  const res = output?.result.cables.find((c) => c.id === selected);
  if (!selected) {
    details.textContent = 'Select a cable row to see its status, iterations and the critique\'s history.';
    return;
  }
  if (!res) {
    details.textContent = `${selected}: not estimated yet.`;
    return;
  }
  details.replaceChildren(...cableDetails(res));
}

function select(id: string | null): void {
  selected = id;
  renderPanel(history.state);
  redraw();
}

function renderLayers(): void {
  const names: [keyof Layers, string][] = [
    ['curves', 'fitted curves'],
    ['skeleton', 'skeleton points'],
    ['windows', 'evaluation windows'],
    ['mask', 'mask (selected cable)'],
    ['edges', 'edge map'],
    ['annotation', 'connector & starts'],
  ];
  $('layers').replaceChildren(
    ...names.map(([key, text]) => {
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = layers[key];
      box.dataset.testid = `layer-${key}`;
      box.setAttribute('data-testid', `layer-${key}`);
      box.addEventListener('change', () => {
        layers = { ...layers, [key]: box.checked };
        persist();
        redraw();
      });
      label.append(box, ` ${text}`);
      return label;
    }),
  );
}

function setMode(m: typeof mode): void {
  mode = m;
  if (m !== 'pick') pickTarget = null;
  stage.classList.toggle('picking', m === 'pick');
  stage.classList.toggle('cornering', m === 'corners');
  $('mode-corners').classList.toggle('active', m === 'corners');
  $('mode-hint').textContent =
    m === 'corners' ? 'click the first, then the second connector corner' : m === 'pick' ? `click on cable ${pickTarget} to take its colour` : 'drag to pan, wheel to zoom';
}

// ---- settings ----------------------------------------------------------------------------

/** What a session keeps: the estimation settings and the layers. */
type Settings = EstimateSettings & { layers?: Layers };

const readSettings = (): Settings => ({ ...readEstimateSettings(), layers });

function writeSettings(s: Partial<Settings>): void {
  writeEstimateSettings(s);
  if (s.layers) layers = { ...DEFAULT_LAYERS, ...s.layers };
}

// ---- persistence -----------------------------------------------------------------------------

let persistTimer: ReturnType<typeof setTimeout> | undefined;
let persistChain: Promise<void> = Promise.resolve();
function persist(): void {
  clearTimeout(persistTimer);
  persistTimer = setTimeout(() => {
    const session = { photo: photo ? { name: photo.name, bytes: photo.bytes } : null, annotation: history.state, settings: readSettings() };
    persistChain = persistChain.then(() => saveSession(session)).catch((e) => say(`could not keep the session in this browser: ${(e as Error).message}`, 'error'));
  }, 250);
}

async function refreshLibrary(): Promise<void> {
  const sel = $<HTMLSelectElement>('library');
  const names = await listSpecs().catch(() => [] as string[]);
  sel.replaceChildren(new Option('Library…', ''), ...names.map((n) => new Option(n, n)));
}

// ---- photo loading ---------------------------------------------------------------------------

async function openPhoto(bytes: Uint8Array, name: string, opts: { keepAnnotation?: boolean } = {}): Promise<boolean> {
  if (bytes.length > MAX_FILE_BYTES) {
    say(`${name}: the file is ${(bytes.length / 1e6).toFixed(0)} MB, more than the ${MAX_FILE_BYTES / 1e6} MB this app opens`, 'error');
    return false;
  }
  say(`decoding ${name}…`);
  let decoded: DecodedPhoto;
  try {
    await engine.ready;
    decoded = await engine.decode(bytes);
  } catch (e) {
    // The worker keeps the previous photo when a new one fails to decode.
    say(`${name}: ${errorText(e)}`, 'error');
    return false;
  }
  const bitmap = await createImageBitmap(new ImageData(decoded.rgba as Uint8ClampedArray<ArrayBuffer>, decoded.width, decoded.height));
  photo?.bitmap.close();
  photo = { ...decoded, name, bytes, bitmap };
  output = null;
  outputSpec = null;
  setExportsEnabled(false);
  $('result-summary').textContent = '';
  $('drop-hint').hidden = true;
  if (!opts.keepAnnotation) {
    // The annotation stays (a harness type is often photographed again); only the image name follows the photo.
    history.apply((a) => ({ ...a, image: name }));
  }
  fit();
  say(`${name}: ${decoded.width} × ${decoded.height} px${decoded.orientation > 1 ? `, EXIF orientation ${decoded.orientation} applied` : ''}`);
  persist();
  renderPanel(history.state);
  return true;
}

async function openFile(file: File): Promise<void> {
  if (file.type && !file.type.startsWith('image/')) {
    say(`${file.name}: not an image (${file.type}); open a JPEG, PNG or WebP photo`, 'error');
    return;
  }
  if (file.size > MAX_FILE_BYTES) {
    say(`${file.name}: the file is ${(file.size / 1e6).toFixed(0)} MB, more than the ${MAX_FILE_BYTES / 1e6} MB this app opens`, 'error');
    return;
  }
  await openPhoto(new Uint8Array(await file.arrayBuffer()), file.name);
}

async function loadDemo(run: boolean): Promise<void> {
  try {
    const base = import.meta.env.BASE_URL;
    const [img, spec] = await Promise.all([fetch(`${base}samples/demo.png`), fetch(`${base}samples/demo.harness.json`)]);
    if (!img.ok || !spec.ok) throw new Error('the bundled demo files are missing from this site');
    const specValue = validateHarnessSpec(parseJson(await spec.text(), 'demo.harness.json'));
    if (!(await openPhoto(new Uint8Array(await img.arrayBuffer()), 'demo.png', { keepAnnotation: true }))) return;
    history.replace(fromSpec(specValue));
    if (run) await runEstimate();
  } catch (e) {
    say(`demo: ${errorText(e)}`, 'error');
  }
}

// ---- specs -----------------------------------------------------------------------------------

function applySpec(spec: HarnessSpec, source: string): void {
  if (photo) {
    const outside = [spec.connector.first_corner, spec.connector.second_corner].some(([x, y]) => x < 0 || y < 0 || x >= photo!.width || y >= photo!.height);
    if (outside) say(`${source}: loaded, but its connector corners lie outside this ${photo.width} × ${photo.height} photo — move them`, 'error');
    else say(`${source}: ${spec.cables.length} cables loaded`);
  } else say(`${source}: ${spec.cables.length} cables loaded`);
  history.replace({ ...fromSpec(spec), image: photo?.name ?? spec.image ?? null });
}

async function openSpecFile(file: File): Promise<void> {
  try {
    const spec = validateHarnessSpec(parseJson(await file.text(), file.name));
    applySpec(spec, file.name);
  } catch (e) {
    say(`${file.name}: ${errorText(e)} — the current annotation is unchanged`, 'error');
  }
}

function currentSpec(): HarnessSpec | null {
  try {
    return toSpec(history.state);
  } catch (e) {
    say(`the spec is not complete: ${errorText(e)}`, 'error');
    return null;
  }
}

// ---- estimation ------------------------------------------------------------------------------

async function runEstimate(): Promise<void> {
  if (running) return;
  if (!photo) return say('open a photo first', 'error');
  const spec = currentSpec();
  if (!spec) return;
  let options: WorkerOptions;
  try {
    options = workerOptions(readSettings());
  } catch (e) {
    return say(errorText(e), 'error');
  }
  running = true;
  setRunning(true);
  const total = spec.cables.length - (spec.exclude?.length ?? 0);
  const progress = $<HTMLProgressElement>('progress');
  progress.hidden = false;
  progress.max = total;
  progress.value = 0;
  $('progress-text').textContent = `estimating 0 / ${total}…`;
  say('');
  try {
    runAbort = new AbortController();
    const out = await engine.estimate(spec, options, (p) => {
      if (p.type === 'iteration') {
        // Within a cable: a sixth of the bar per critique iteration (at most 6, Section 3.4).
        progress.value = p.index + Math.min(p.iteration, 6) / 6;
        $('progress-text').textContent = `cable ${p.index + 1} / ${p.total} (${p.id}): iteration ${p.iteration}${p.problem ? `, ${p.problem} → ${p.action || 'no action'}` : ', no problem found'}`;
        return;
      }
      progress.value = p.done;
      $('progress-text').textContent = `cable ${p.done} / ${p.total}: ${p.id} ${p.status} after ${p.iterations} iteration(s)`;
    }, runAbort.signal);
    output = out;
    outputSpec = spec;
    const ok = out.result.cables.filter((c) => c.status === 'ok').length;
    $('result-summary').textContent = `${ok} / ${out.result.cables.length} cables ok`;
    $('progress-text').textContent = `done in ${out.result.elapsed_ms.toFixed(0)} ms (${options.algorithm.toUpperCase()}${options.critique ? '-C' : ''}, ${options.pxPerD} px/D${options.refinements === NO_REFINEMENTS ? ", the paper's method" : ''})`;
    if (out.result.notices?.length) say(out.result.notices.join('; '));
    setExportsEnabled(true);
  } catch (e) {
    if (e instanceof CancelledError) $('progress-text').textContent = 'cancelled';
    else say(`estimation failed: ${errorText(e)}`, 'error');
  } finally {
    runAbort = null;
    running = false;
    setRunning(false);
    progress.hidden = true;
    renderPanel(history.state);
    redraw();
  }
}

function setRunning(on: boolean): void {
  $<HTMLButtonElement>('run').disabled = on;
  $<HTMLButtonElement>('cancel').disabled = !on;
}

function setExportsEnabled(on: boolean): void {
  for (const id of ['export-json', 'export-csv', 'export-png']) $<HTMLButtonElement>(id).disabled = !on;
}

const baseName = () => (photo?.name ?? 'harness').replace(/\.[^.]+$/, '');

async function exportPng(): Promise<void> {
  if (!photo || !output) return;
  const off = document.createElement('canvas');
  off.width = photo.width;
  off.height = photo.height;
  const c = off.getContext('2d')!;
  drawScene(c, { scale: 1, offsetX: 0, offsetY: 0 }, { ...scene(), layers: { ...layers, annotation: false } }, new LayerCache(), [photo.width, photo.height]);
  const blob = await new Promise<Blob | null>((res) => off.toBlob(res, 'image/png'));
  if (!blob) return say('the overlay could not be encoded as PNG (image too large for this browser?)', 'error');
  download(`${baseName()}.overlay.png`, blob);
}

// ---- pointer interaction -----------------------------------------------------------------------

type Drag =
  | { kind: 'pan'; last: Vec2; moved: number; start: Vec2 }
  | { kind: 'corner'; which: 'first' | 'second' }
  | { kind: 'start'; id: string };

const pointers = new Map<number, Vec2>();
let drag: Drag | null = null;
let pinchDistance = 0;

const localPoint = (ev: { clientX: number; clientY: number }): Vec2 => {
  const r = canvas.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
};

function hitHandle(screen: Vec2): Drag | null {
  const a = history.state;
  const near = (p: Vec2 | null) => p !== null && Math.hypot(...(imageToScreen(view, p).map((v, i) => v - screen[i]!) as [number, number])) <= HANDLE + 3;
  if (layers.annotation) {
    if (near(a.first_corner)) return { kind: 'corner', which: 'first' };
    if (near(a.second_corner)) return { kind: 'corner', which: 'second' };
    for (const [id, p] of displayedStarts(a)) if (near(p)) return { kind: 'start', id };
  }
  return null;
}

canvas.addEventListener('pointerdown', (ev) => {
  canvas.setPointerCapture(ev.pointerId);
  const p = localPoint(ev);
  pointers.set(ev.pointerId, p);
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    pinchDistance = Math.hypot(a![0] - b![0], a![1] - b![1]);
    drag = null;
    return;
  }
  drag = (mode !== 'pick' && hitHandle(p)) || { kind: 'pan', last: p, moved: 0, start: p };
});

canvas.addEventListener('pointermove', (ev) => {
  const p = localPoint(ev);
  const px = photo ? pixelUnder(view, p, photo.width, photo.height) : null;
  $('cursor').textContent = px ? `x ${px[0]}, y ${px[1]}` : '–';
  if (!pointers.has(ev.pointerId)) return;
  pointers.set(ev.pointerId, p);
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    const d = Math.hypot(a![0] - b![0], a![1] - b![1]);
    if (pinchDistance > 0) view = zoomAt(view, [(a![0] + b![0]) / 2, (a![1] + b![1]) / 2], d / pinchDistance);
    pinchDistance = d;
    return redraw();
  }
  if (!drag) return;
  if (drag.kind === 'pan') {
    view = pan(view, p[0] - drag.last[0], p[1] - drag.last[1]);
    drag.moved = Math.max(drag.moved, Math.hypot(p[0] - drag.start[0], p[1] - drag.start[1]));
    drag.last = p;
    return redraw();
  }
  const img = clampToPhoto(screenToImage(view, p));
  if (drag.kind === 'corner') history.preview(moveCorner(drag.which, img));
  else history.preview(overrideStart(drag.id, img));
});

const endPointer = (ev: PointerEvent) => {
  pointers.delete(ev.pointerId);
  if (pointers.size < 2) pinchDistance = 0;
  const d = drag;
  drag = null;
  if (!d) return;
  if (d.kind !== 'pan') return history.commitPreview();
  if (d.moved < 4 && ev.type === 'pointerup') click(localPoint(ev));
};
canvas.addEventListener('pointerup', endPointer);
canvas.addEventListener('pointercancel', endPointer);

canvas.addEventListener('dblclick', (ev) => {
  const h = hitHandle(localPoint(ev));
  if (h?.kind === 'start') history.apply(resetStart(h.id));
});

canvas.addEventListener(
  'wheel',
  (ev) => {
    ev.preventDefault();
    view = zoomAt(view, localPoint(ev), Math.exp(-ev.deltaY * (ev.deltaMode === 1 ? 0.05 : 0.0015)));
    redraw();
  },
  { passive: false },
);

function clampToPhoto(p: Vec2): Vec2 {
  if (!photo) return p;
  return [Math.min(photo.width - 1, Math.max(0, round1(p[0]))), Math.min(photo.height - 1, Math.max(0, round1(p[1])))];
}
const round1 = (v: number) => Math.round(v * 10) / 10;

/** A click (no drag) on the photo: places a corner or picks a colour, depending on the mode. */
function click(screen: Vec2): void {
  if (mode === 'idle' || !photo) return;
  const px = pixelUnder(view, screen, photo.width, photo.height);
  if (!px) {
    const [x, y] = screenToImage(view, screen).map(Math.round);
    say(`the click at (${x}, ${y}) is outside the ${photo.width} × ${photo.height} photo; nothing was changed`, 'error');
    return;
  }
  if (mode === 'corners') {
    const before = history.state;
    // Pixel centres: the click lands on the pixel's centre.
    history.apply(placeCorner([px[0] + 0.5, px[1] + 0.5]));
    if (before.first_corner && !before.second_corner) setMode('idle');
    return;
  }
  if (mode === 'pick' && pickTarget) {
    const color = medianColor(photo.rgba, photo.width, photo.height, px[0], px[1], 2);
    history.apply(updateCable(pickTarget, { color_rgb: color }));
    say(`${pickTarget}: colour ${hex(color)} (median of the 5 × 5 patch at ${px[0]}, ${px[1]})`);
    setMode('idle');
    renderPanel(history.state);
  }
}

// ---- wiring ------------------------------------------------------------------------------------

history.subscribe((a) => {
  renderPanel(a);
  persist();
  redraw();
});

$<HTMLInputElement>('image-input').addEventListener('change', async (ev) => {
  const input = ev.target as HTMLInputElement;
  const f = input.files?.[0];
  if (f) await openFile(f);
  input.value = '';
});
$<HTMLInputElement>('spec-input').addEventListener('change', async (ev) => {
  const input = ev.target as HTMLInputElement;
  const f = input.files?.[0];
  if (f) await openSpecFile(f);
  input.value = '';
});
$('load-demo').addEventListener('click', () => void loadDemo(true));
$('save-spec').addEventListener('click', () => {
  const spec = currentSpec();
  if (spec) download(`${baseName()}.harness.json`, JSON.stringify(spec, null, 2) + '\n', 'application/json');
});
$('library-save').addEventListener('click', async () => {
  const spec = currentSpec();
  if (!spec) return;
  const name = prompt('Name for this harness type in the library:', $<HTMLSelectElement>('library').value || baseName());
  if (!name) return;
  await saveSpec(name, spec).then(
    () => say(`kept "${name}" in the library`),
    (e) => say(`could not keep the spec: ${(e as Error).message}`, 'error'),
  );
  await refreshLibrary();
  $<HTMLSelectElement>('library').value = name;
});
$('library').addEventListener('change', async () => {
  const name = $<HTMLSelectElement>('library').value;
  if (!name) return;
  const spec = await loadSpec(name).catch(() => undefined);
  if (!spec) return say(`"${name}" is not in the library any more`, 'error');
  try {
    applySpec(validateHarnessSpec(spec), `library "${name}"`);
  } catch (e) {
    say(`library "${name}": ${errorText(e)}`, 'error');
  }
});
$('library-delete').addEventListener('click', async () => {
  const name = $<HTMLSelectElement>('library').value;
  if (!name) return say('choose a spec in the library first', 'error');
  await deleteSpec(name);
  await refreshLibrary();
  say(`removed "${name}" from the library`);
});
$('undo').addEventListener('click', () => history.undo());
$('redo').addEventListener('click', () => history.redo());
$('fit').addEventListener('click', fit);
$('zoom-in').addEventListener('click', () => ((view = zoomAt(view, [stage.clientWidth / 2, stage.clientHeight / 2], 1.25)), redraw()));
$('zoom-out').addEventListener('click', () => ((view = zoomAt(view, [stage.clientWidth / 2, stage.clientHeight / 2], 0.8)), redraw()));
$('mode-corners').addEventListener('click', () => setMode(mode === 'corners' ? 'idle' : 'corners'));
$('flip-exit').addEventListener('click', () => history.apply(flipExitSide));
$('add-cable').addEventListener('click', () => history.apply(addCable()));
const numberField = (id: string, edit: (v: number) => ReturnType<typeof setWidth>, what: string) =>
  $<HTMLInputElement>(id).addEventListener('change', (ev) => {
    const input = ev.target as HTMLInputElement;
    const v = Number(input.value);
    if (!(v > 0)) {
      say(`${what} must be a positive number of mm, got "${input.value}"`, 'error');
      return;
    }
    history.apply(edit(v));
  });
numberField('width-mm', setWidth, 'the connector width');
numberField('diameter-mm', setDiameter, 'the cable diameter');
$('run').addEventListener('click', () => void runEstimate());
$('cancel').addEventListener('click', () => runAbort?.abort());
$('export-json').addEventListener('click', () => output && download(`${baseName()}.result.json`, resultJson(output.result), 'application/json'));
$('export-csv').addEventListener('click', () => output && outputSpec && download(`${baseName()}.result.csv`, resultCsv(output.result, outputSpec), 'text/csv'));
$('export-png').addEventListener('click', () => void exportPng());
for (const id of ['algorithm', 'critique', 'px-per-d', 'thr1', 'thr2', 'thr3', 'canny-low', 'canny-high', 'paper']) $(id).addEventListener('change', persist);

window.addEventListener('keydown', (ev) => {
  if ((ev.target as HTMLElement).closest('input,textarea,select')) return;
  const mod = ev.ctrlKey || ev.metaKey;
  if (mod && ev.key.toLowerCase() === 'z') {
    ev.preventDefault();
    if (ev.shiftKey) history.redo();
    else history.undo();
  } else if (mod && ev.key.toLowerCase() === 'y') {
    ev.preventDefault();
    history.redo();
  } else if (ev.key === 'Escape') setMode('idle');
});

// Drag and drop, paste.
dropZone(stage, 'Files', 'dragover', (data) => {
  const f = data.files[0];
  if (f) void (f.name.endsWith('.json') ? openSpecFile(f) : openFile(f));
});
window.addEventListener('paste', (ev) => {
  const item = [...(ev.clipboardData?.items ?? [])].find((i) => i.kind === 'file');
  const f = item?.getAsFile();
  if (f) void openFile(f);
});
new ResizeObserver(() => redraw()).observe(stage);

// ---- start ---------------------------------------------------------------------------------------

async function start(): Promise<void> {
  writeEstimateSettings(DEFAULT_ESTIMATE_SETTINGS);
  renderLayers();
  setMode('idle');
  renderPanel(history.state);
  void refreshLibrary();
  engine.ready.catch((e) => say(errorText(e), 'error'));
  const params = new URLSearchParams(location.search);
  if (params.has('demo')) return loadDemo(true);
  const session = await loadSession().catch(() => undefined);
  if (session) {
    if (session.settings) writeSettings(session.settings as Partial<Settings>);
    renderLayers();
    history.reset(session.annotation);
    if (session.photo) await openPhoto(session.photo.bytes, session.photo.name, { keepAnnotation: true });
    say(session.photo ? `restored ${session.photo.name} and its annotation` : 'restored the annotation');
  }
}

if ('serviceWorker' in navigator && import.meta.env.PROD) {
  navigator.serviceWorker.register(`${import.meta.env.BASE_URL}sw.js`).catch((e) => console.warn('service worker not registered', e));
}

void start();
