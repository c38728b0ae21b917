// The photo and its overlays on the canvas: drawing at most once per frame, fitting and
// zooming the view, and the layer switches.

import type { Vec2 } from '../../contract/types.ts';
import { displayedStarts, withLiveCorners } from '../annotation.ts';
import type { App } from '../context.ts';
import { $, el } from '../dom.ts';
import { drawScene, type Layers } from '../overlay.ts';
import { fitToView, zoomAt } from '../viewport.ts';

/** What the overlay renderer draws, from the app's state. */
export function sceneOf(app: App) {
  const { photo, output, selected, layers, liveCorners, liveStarts } = app.state;
  const a = withLiveCorners(app.history.state, liveCorners, liveStarts);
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

const LAYER_NAMES: [keyof Layers, string][] = [
  ['curves', 'fitted curves'],
  ['skeleton', 'skeleton points'],
  ['windows', 'evaluation windows'],
  ['mask', 'mask (selected cable)'],
  ['edges', 'edge map'],
  ['annotation', 'connector & starts'],
];

/** The layer checkboxes, from the state's layers (again after a session restores them). */
export function renderLayers(app: App): void {
  $('layers').replaceChildren(
    ...LAYER_NAMES.map(([key, text]) => {
      const box = el('input', { type: 'checkbox', 'data-testid': `layer-${key}` });
      box.checked = app.state.layers[key];
      box.addEventListener('change', () => {
        app.state.layers = { ...app.state.layers, [key]: box.checked };
        app.persist();
        app.redraw();
      });
      return el('label', {}, box, ` ${text}`);
    }),
  );
}

export function installCanvasView(app: App): void {
  const { canvas, stage, state } = app;
  const ctx = canvas.getContext('2d')!;
  let frameRequested = false;
  app.redraw = () => {
    // The current view transform, for tests and tools that click image pixels (set at once, not at the next frame).
    canvas.dataset.view = JSON.stringify(state.view);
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
      drawScene(ctx, state.view, sceneOf(app), app.cache, [w, h]);
      $('zoom-level').textContent = `zoom ${(state.view.scale * 100).toFixed(state.view.scale < 0.1 ? 1 : 0)} %`;
    });
  };
  app.fit = () => {
    if (!state.photo) return;
    state.view = fitToView(state.photo.width, state.photo.height, stage.clientWidth, stage.clientHeight);
    app.redraw();
  };
  const zoomCentre = (factor: number) => {
    state.view = zoomAt(state.view, [stage.clientWidth / 2, stage.clientHeight / 2], factor);
    app.redraw();
  };
  $('fit').addEventListener('click', () => app.fit());
  $('zoom-in').addEventListener('click', () => zoomCentre(1.25));
  $('zoom-out').addEventListener('click', () => zoomCentre(0.8));
  new ResizeObserver(() => app.redraw()).observe(stage);
  renderLayers(app);
}
