// The pointer on the photo: pan (drag), zoom (wheel, pinch), dragging the connector corners
// and start handles, and clicks that place a corner or pick a cable's colour by mode.

import type { Vec2 } from '../../contract/types.ts';
import { addFreeCable, addViaPoint, displayedStarts, moveCorner, overrideStart, placeCorner, resetStart, setStartDirection, updateCable } from '../annotation.ts';
import type { App, Mode } from '../context.ts';
import { $ } from '../dom.ts';
import { HANDLE } from '../overlay.ts';
import { imageToScreen, medianColor, pan, pixelUnder, screenToImage, zoomAt } from '../viewport.ts';
import { hex } from './cable-table.ts';

type Drag =
  | { kind: 'pan'; last: Vec2; moved: number; start: Vec2 }
  | { kind: 'corner'; which: 'first' | 'second' }
  | { kind: 'start'; id: string }
  /** Free cables: Shift-drag from a start sets the direction the cable leaves in. */
  | { kind: 'direction'; id: string };

const round1 = (v: number) => Math.round(v * 10) / 10;

export function installPointer(app: App): void {
  const { canvas, stage, state, history } = app;
  const pointers = new Map<number, Vec2>();
  let drag: Drag | null = null;
  let pinchDistance = 0;

  app.setMode = (m: Mode) => {
    const was = state.mode;
    state.mode = m;
    if (m !== 'pick') state.pickTarget = null;
    stage.classList.toggle('picking', m === 'pick');
    stage.classList.toggle('cornering', m === 'corners');
    stage.classList.toggle('fixing', m === 'via');
    stage.classList.toggle('picking-ends', m === 'ends');
    $('mode-corners').classList.toggle('active', m === 'corners');
    $('mode-ends').classList.toggle('active', m === 'ends');
    $('mode-hint').textContent =
      m === 'corners'
        ? 'click the first, then the second connector corner'
        : m === 'pick'
          ? `click on cable ${state.pickTarget} to take its colour`
          : m === 'ends'
            ? 'click one end of each cable: it is added with the colour under the click (Esc when done)'
            : m === 'via'
            ? `click where cable ${state.selected} really runs: it is estimated again through the point (Esc when done)`
            : 'drag to pan, wheel to zoom';
    // The selected cable's details show whether a click fixes it.
    if ((was === 'via') !== (m === 'via')) app.renderPanel();
  };

  const localPoint = (ev: { clientX: number; clientY: number }): Vec2 => {
    const r = canvas.getBoundingClientRect();
    return [ev.clientX - r.left, ev.clientY - r.top];
  };

  const hitHandle = (screen: Vec2): Drag | null => {
    const a = history.state;
    const near = (p: Vec2 | null) => p !== null && Math.hypot(...(imageToScreen(state.view, p).map((v, i) => v - screen[i]!) as [number, number])) <= HANDLE + 3;
    if (state.layers.annotation) {
      if (a.kind === 'harness' && near(a.first_corner)) return { kind: 'corner', which: 'first' };
      if (a.kind === 'harness' && near(a.second_corner)) return { kind: 'corner', which: 'second' };
      for (const [id, p] of displayedStarts(a)) if (near(p)) return { kind: 'start', id };
    }
    return null;
  };

  const clampToPhoto = (p: Vec2): Vec2 => {
    const photo = state.photo;
    if (!photo) return p;
    return [Math.min(photo.width - 1, Math.max(0, round1(p[0]))), Math.min(photo.height - 1, Math.max(0, round1(p[1])))];
  };

  /** A click (no drag) on the photo: places a corner or picks a colour, depending on the mode. */
  const click = (screen: Vec2): void => {
    const photo = state.photo;
    if (state.mode === 'idle' || !photo) return;
    const px = pixelUnder(state.view, screen, photo.width, photo.height);
    if (!px) {
      const [x, y] = screenToImage(state.view, screen).map(Math.round);
      app.say(`the click at (${x}, ${y}) is outside the ${photo.width} × ${photo.height} photo; nothing was changed`, 'error');
      return;
    }
    if (state.mode === 'corners') {
      const before = history.state;
      // Pixel centres: the click lands on the pixel's centre.
      history.apply(placeCorner([px[0] + 0.5, px[1] + 0.5]));
      if (before.first_corner && !before.second_corner) app.setMode('idle');
      return;
    }
    if (state.mode === 'ends') {
      const color = medianColor(photo.rgba, photo.width, photo.height, px[0], px[1], 2);
      history.apply(addFreeCable([px[0] + 0.5, px[1] + 0.5], color));
      const added = history.state.cables[history.state.cables.length - 1]!;
      app.say(`${added.id}: starts at (${px[0]}, ${px[1]}), colour ${hex(color)} (median of the 5 × 5 patch there)`);
      app.renderPanel();
      return;
    }
    if (state.mode === 'via') {
      const id = state.selected;
      if (!id || !history.state.cables.some((c) => c.id === id)) return app.setMode('idle');
      history.apply(addViaPoint(id, [px[0] + 0.5, px[1] + 0.5]));
      // The estimate clears the message line when it starts; what the click did is said after.
      void app.runEstimate().then(() => {
        if (!$('message').textContent) app.say(`${id}: estimated again through (${px[0]}, ${px[1]}); the point is kept in the spec (via_px)`);
      });
      return;
    }
    if (state.mode === 'pick' && state.pickTarget) {
      const target = state.pickTarget;
      const color = medianColor(photo.rgba, photo.width, photo.height, px[0], px[1], 2);
      history.apply(updateCable(target, { color_rgb: color }));
      app.say(`${target}: colour ${hex(color)} (median of the 5 × 5 patch at ${px[0]}, ${px[1]})`);
      app.setMode('idle');
      app.renderPanel();
    }
  };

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
    let hit = state.mode !== 'pick' ? hitHandle(p) : null;
    if (hit?.kind === 'start' && ev.shiftKey && history.state.kind === 'free') hit = { kind: 'direction', id: hit.id };
    drag = hit || { kind: 'pan', last: p, moved: 0, start: p };
  });

  canvas.addEventListener('pointermove', (ev) => {
    const p = localPoint(ev);
    const px = state.photo ? pixelUnder(state.view, p, state.photo.width, state.photo.height) : null;
    $('cursor').textContent = px ? `x ${px[0]}, y ${px[1]}` : '–';
    if (!pointers.has(ev.pointerId)) return;
    pointers.set(ev.pointerId, p);
    if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const d = Math.hypot(a![0] - b![0], a![1] - b![1]);
      if (pinchDistance > 0) state.view = zoomAt(state.view, [(a![0] + b![0]) / 2, (a![1] + b![1]) / 2], d / pinchDistance);
      pinchDistance = d;
      return app.redraw();
    }
    if (!drag) return;
    if (drag.kind === 'pan') {
      state.view = pan(state.view, p[0] - drag.last[0], p[1] - drag.last[1]);
      drag.moved = Math.max(drag.moved, Math.hypot(p[0] - drag.start[0], p[1] - drag.start[1]));
      drag.last = p;
      return app.redraw();
    }
    const img = clampToPhoto(screenToImage(state.view, p));
    if (drag.kind === 'corner') history.preview(moveCorner(drag.which, img));
    else if (drag.kind === 'direction') history.preview(setStartDirection(drag.id, img));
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
    // A free cable's start is its click: double-click lets the engine find its direction.
    if (h?.kind === 'start') history.apply(history.state.kind === 'free' ? setStartDirection(h.id, null) : resetStart(h.id));
  });

  canvas.addEventListener(
    'wheel',
    (ev) => {
      ev.preventDefault();
      state.view = zoomAt(state.view, localPoint(ev), Math.exp(-ev.deltaY * (ev.deltaMode === 1 ? 0.05 : 0.0015)));
      app.redraw();
    },
    { passive: false },
  );

  $('mode-corners').addEventListener('click', () => app.setMode(state.mode === 'corners' ? 'idle' : 'corners'));
  window.addEventListener('keydown', (ev) => {
    if (ev.key === 'Escape' && !(ev.target as HTMLElement).closest('input,textarea,select')) app.setMode('idle');
  });
  app.setMode('idle');
}
