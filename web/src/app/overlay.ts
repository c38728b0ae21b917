// The overlay renderer: the photo and every layer (fitted curves, skeletons, windows,
// the selected cable's mask, the edge map, the annotation) drawn through the viewport.
// Geometry is drawn in screen space so lines stay one screen pixel sharp at any zoom.

import type { ResultFile, Rgb, Vec2 } from '../contract/types.ts';
import type { EstimateOutput } from '../engine/driver.ts';
import { applyAffine, invertAffine, type FramePlan } from '../engine/preprocess.ts';
import { contrasting } from '../engine/raster.ts';
import type { Annotation } from './annotation.ts';
import { imageToScreen, type Viewport } from './viewport.ts';

export interface Layers {
  curves: boolean;
  skeleton: boolean;
  windows: boolean;
  mask: boolean;
  edges: boolean;
  annotation: boolean;
}

export const DEFAULT_LAYERS: Layers = { curves: true, skeleton: false, windows: false, mask: false, edges: false, annotation: true };

export interface Scene {
  image: CanvasImageSource | null;
  imageSize: Vec2;
  annotation: Annotation;
  starts: Map<string, Vec2>;
  output: EstimateOutput | null;
  selected: string | null;
  layers: Layers;
}

const css = (c: Rgb, a = 1) => `rgba(${c[0]},${c[1]},${c[2]},${a})`;

/** Canvas transform (a, b, c, d, e, f) from working-frame pixels to the screen. */
export function workingToScreen(plan: FramePlan, v: Viewport): [number, number, number, number, number, number] {
  const m = invertAffine(plan.toWorking);
  const s = v.scale;
  return [s * m[0], s * m[3], s * m[1], s * m[4], s * m[2] + v.offsetX, s * m[5] + v.offsetY];
}

/** A working-frame bitmap of a mask (1 byte per pixel or run lengths) in one colour. */
export function maskCanvas(size: Vec2, fill: Rgb, alpha: number, data: { bytes?: Uint8Array; runs?: [number, number][] }): OffscreenCanvas | HTMLCanvasElement {
  const [w, h] = size;
  const canvas = typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  const ctx = canvas.getContext('2d') as CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D;
  const img = ctx.createImageData(w, h);
  const a = Math.round(alpha * 255);
  const set = (i: number) => {
    img.data[4 * i] = fill[0];
    img.data[4 * i + 1] = fill[1];
    img.data[4 * i + 2] = fill[2];
    img.data[4 * i + 3] = a;
  };
  if (data.bytes) data.bytes.forEach((v, i) => v && set(i));
  if (data.runs) for (const [start, len] of data.runs) for (let i = start; i < start + len; i++) set(i);
  ctx.putImageData(img, 0, 0);
  return canvas;
}

/** Layer bitmaps are rebuilt only when their source changes. */
export class LayerCache {
  private key = new Map<string, unknown>();
  private value = new Map<string, CanvasImageSource>();
  get(name: string, source: unknown, build: () => CanvasImageSource): CanvasImageSource {
    if (this.key.get(name) !== source || !this.value.has(name)) {
      this.key.set(name, source);
      this.value.set(name, build());
    }
    return this.value.get(name)!;
  }
}

export function drawScene(ctx: CanvasRenderingContext2D, view: Viewport, scene: Scene, cache: LayerCache, viewSize: Vec2): void {
  ctx.save();
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, viewSize[0], viewSize[1]);
  ctx.restore();
  if (scene.image) {
    ctx.save();
    // Zoomed in, every photo pixel is a crisp square so a corner can be clicked to the pixel.
    ctx.imageSmoothingEnabled = view.scale < 1;
    ctx.transform(view.scale, 0, 0, view.scale, view.offsetX, view.offsetY);
    ctx.drawImage(scene.image, 0, 0);
    ctx.restore();
  }
  const out = scene.output;
  const debug = out?.debug;
  const colorOf = new Map(scene.annotation.cables.map((c) => [c.id, c.color_rgb] as const));
  if (debug) {
    const t = workingToScreen(debug.plan, view);
    const drawWorkingBitmap = (bmp: CanvasImageSource) => {
      ctx.save();
      ctx.imageSmoothingEnabled = false;
      ctx.transform(...t);
      ctx.drawImage(bmp, -0.5, -0.5);
      ctx.restore();
    };
    if (scene.layers.edges) drawWorkingBitmap(cache.get('edges', debug.edges, () => maskCanvas(debug.plan.size, [255, 0, 255], 0.55, { bytes: debug.edges })));
    const sel = debug.cables.find((c) => c.id === scene.selected);
    const last = sel?.iterations[sel.iterations.length - 1];
    if (scene.layers.mask && sel && last) {
      const color = colorOf.get(sel.id) ?? [0, 255, 255];
      drawWorkingBitmap(cache.get('mask', last, () => maskCanvas(debug.plan.size, contrasting(color), 0.6, { runs: last.mask_runs })));
    }
    const toScreen = (p: Vec2): Vec2 => imageToScreen(view, applyAffine(invertAffine(debug.plan.toWorking), p));
    for (const c of debug.cables) {
      if (scene.selected && c.id !== scene.selected) continue;
      const it = c.iterations[c.iterations.length - 1];
      if (!it) continue;
      if (scene.layers.windows) {
        ctx.strokeStyle = 'rgba(255,255,0,0.8)';
        ctx.lineWidth = 1;
        for (const [x0, y0, x1, y1] of it.windows) {
          ctx.beginPath();
          ([[x0, y0], [x1, y0], [x1, y1], [x0, y1]] as Vec2[]).map(toScreen).forEach((p, i) => (i ? ctx.lineTo(...p) : ctx.moveTo(...p)));
          ctx.closePath();
          ctx.stroke();
        }
      }
      if (scene.layers.skeleton) {
        ctx.fillStyle = css(contrasting(colorOf.get(c.id) ?? [255, 255, 255]));
        for (const p of it.skeleton) {
          const [x, y] = toScreen(p);
          ctx.fillRect(x - 1.5, y - 1.5, 3, 3);
        }
      }
    }
  }
  if (out && scene.layers.curves) drawCurves(ctx, view, out.result, colorOf, scene.selected);
  if (scene.layers.annotation) drawAnnotation(ctx, view, scene);
}

function drawCurves(ctx: CanvasRenderingContext2D, view: Viewport, result: ResultFile, colorOf: Map<string, Rgb>, selected: string | null): void {
  ctx.lineJoin = 'round';
  ctx.lineCap = 'round';
  for (const c of result.cables) {
    if (c.polyline.length < 2) continue;
    const color = colorOf.get(c.id) ?? [255, 255, 255];
    const highlight = selected === c.id;
    const dim = selected !== null && !highlight;
    const path = new Path2D();
    c.polyline.map((p) => imageToScreen(view, p)).forEach((p, i) => (i ? path.lineTo(...p) : path.moveTo(...p)));
    ctx.strokeStyle = css(contrasting(color), dim ? 0.35 : 1);
    ctx.lineWidth = highlight ? 7 : 4;
    ctx.stroke(path);
    ctx.strokeStyle = css(color, dim ? 0.35 : 1);
    ctx.lineWidth = highlight ? 3.5 : 2;
    // Dashed: the critique did not accept it, or it shares a stretch with a cable of its colour.
    ctx.setLineDash(c.status === 'ok' && !c.shares_curve_with ? [] : [6, 4]);
    ctx.stroke(path);
    ctx.setLineDash([]);
    // Where a harness cable left the y(x) model and was followed along its tangent.
    if (c.free_tail_from_px) {
      const [x, y] = imageToScreen(view, c.free_tail_from_px);
      ctx.beginPath();
      ctx.arc(x, y, highlight ? 6 : 4, 0, 2 * Math.PI);
      ctx.stroke();
    }
  }
}

function drawAnnotation(ctx: CanvasRenderingContext2D, view: Viewport, scene: Scene): void {
  const a = scene.annotation;
  // Free cables have no connector: only their starts (and start directions) are drawn.
  const corners = a.kind === 'free' ? [] : [a.first_corner, a.second_corner].filter((c): c is Vec2 => c !== null).map((p) => imageToScreen(view, p));
  if (corners.length === 2) {
    ctx.strokeStyle = 'rgba(0,200,255,0.9)';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(...corners[0]!);
    ctx.lineTo(...corners[1]!);
    ctx.stroke();
  }
  corners.forEach(([x, y], i) => {
    ctx.fillStyle = i === 0 ? '#00c8ff' : '#ff8c00';
    ctx.strokeStyle = '#000';
    ctx.lineWidth = 1;
    ctx.fillRect(x - HANDLE, y - HANDLE, 2 * HANDLE, 2 * HANDLE);
    ctx.strokeRect(x - HANDLE, y - HANDLE, 2 * HANDLE, 2 * HANDLE);
    ctx.beginPath();
    ctx.moveTo(x - 2 * HANDLE, y);
    ctx.lineTo(x + 2 * HANDLE, y);
    ctx.moveTo(x, y - 2 * HANDLE);
    ctx.lineTo(x, y + 2 * HANDLE);
    ctx.stroke();
  });
  for (const c of a.cables) {
    // The operator's via points: small diamonds in the cable's colour.
    for (const v of c.via_px ?? []) {
      const [x, y] = imageToScreen(view, v);
      ctx.beginPath();
      ctx.moveTo(x, y - HANDLE);
      ctx.lineTo(x + HANDLE, y);
      ctx.lineTo(x, y + HANDLE);
      ctx.lineTo(x - HANDLE, y);
      ctx.closePath();
      ctx.fillStyle = css(c.color_rgb);
      ctx.fill();
      ctx.strokeStyle = '#ff0';
      ctx.lineWidth = scene.selected === c.id ? 2.5 : 1.5;
      ctx.stroke();
    }
    const p = scene.starts.get(c.id);
    if (!p) continue;
    const [x, y] = imageToScreen(view, p);
    if (a.kind === 'free' && c.start_dir) {
      // The direction the cable leaves its start in.
      ctx.beginPath();
      ctx.moveTo(x, y);
      ctx.lineTo(x + 4 * HANDLE * c.start_dir[0], y + 4 * HANDLE * c.start_dir[1]);
      ctx.strokeStyle = '#ff0';
      ctx.lineWidth = 2;
      ctx.stroke();
    }
    ctx.beginPath();
    ctx.arc(x, y, HANDLE, 0, 2 * Math.PI);
    ctx.fillStyle = css(c.color_rgb, c.excluded ? 0.3 : 1);
    ctx.fill();
    ctx.strokeStyle = c.start_px ? '#ff0' : css(contrasting(c.color_rgb));
    ctx.lineWidth = scene.selected === c.id ? 3 : 1.5;
    ctx.stroke();
  }
}

/** Radius of corner and start-point handles, screen px (also their grab distance). */
export const HANDLE = 6;
