// The exports of a result: JSON (the contract's result file), CSV (one row per point) and
// the overlay drawn at the photo's own resolution as PNG.

import type { App } from '../context.ts';
import { $ } from '../dom.ts';
import { download, resultCsv, resultJson } from '../exports.ts';
import { drawScene, LayerCache } from '../overlay.ts';
import { sceneOf } from './canvas-view.ts';

export function installExportButtons(app: App): void {
  const { state } = app;
  app.setExportsEnabled = (on) => {
    for (const id of ['export-json', 'export-csv', 'export-png']) $<HTMLButtonElement>(id).disabled = !on;
  };

  const exportPng = async () => {
    const photo = state.photo;
    if (!photo || !state.output) return;
    const off = document.createElement('canvas');
    off.width = photo.width;
    off.height = photo.height;
    const scene = { ...sceneOf(app), layers: { ...state.layers, annotation: false } };
    drawScene(off.getContext('2d')!, { scale: 1, offsetX: 0, offsetY: 0 }, scene, new LayerCache(), [photo.width, photo.height]);
    const blob = await new Promise<Blob | null>((res) => off.toBlob(res, 'image/png'));
    if (!blob) return app.say('the overlay could not be encoded as PNG (image too large for this browser?)', 'error');
    download(`${app.baseName()}.overlay.png`, blob);
  };

  $('export-json').addEventListener('click', () => state.output && download(`${app.baseName()}.result.json`, resultJson(state.output.result), 'application/json'));
  $('export-csv').addEventListener('click', () => state.output && state.outputSpec && download(`${app.baseName()}.result.csv`, resultCsv(state.output.result, state.outputSpec), 'text/csv'));
  $('export-png').addEventListener('click', () => void exportPng());
}
