// The view transform between image pixels and screen (CSS) pixels: screen = image·scale + offset.
// Pure functions so zoom, pan and fit can be tested without a DOM.

import type { Vec2 } from '../contract/types.ts';

export interface Viewport {
  scale: number;
  offsetX: number;
  offsetY: number;
}

export const MIN_SCALE = 1 / 64;
export const MAX_SCALE = 64;

export const imageToScreen = (v: Viewport, p: Vec2): Vec2 => [p[0] * v.scale + v.offsetX, p[1] * v.scale + v.offsetY];

export const screenToImage = (v: Viewport, p: Vec2): Vec2 => [(p[0] - v.offsetX) / v.scale, (p[1] - v.offsetY) / v.scale];

/** The whole image centred in a view of the given size, with a small margin. */
export function fitToView(imageW: number, imageH: number, viewW: number, viewH: number, margin = 8): Viewport {
  const scale = clampScale(Math.min((viewW - 2 * margin) / imageW, (viewH - 2 * margin) / imageH));
  return { scale, offsetX: (viewW - imageW * scale) / 2, offsetY: (viewH - imageH * scale) / 2 };
}

/** Zooms by `factor` keeping the image point under `screen` fixed (wheel and pinch). */
export function zoomAt(v: Viewport, screen: Vec2, factor: number): Viewport {
  const scale = clampScale(v.scale * factor);
  const anchor = screenToImage(v, screen);
  return { scale, offsetX: screen[0] - anchor[0] * scale, offsetY: screen[1] - anchor[1] * scale };
}

export const pan = (v: Viewport, dx: number, dy: number): Viewport => ({ ...v, offsetX: v.offsetX + dx, offsetY: v.offsetY + dy });

const clampScale = (s: number) => Math.min(MAX_SCALE, Math.max(MIN_SCALE, s));

/** The integer image pixel under a screen point, or null outside the image. */
export function pixelUnder(v: Viewport, screen: Vec2, imageW: number, imageH: number): Vec2 | null {
  const [x, y] = screenToImage(v, screen);
  const px: Vec2 = [Math.floor(x), Math.floor(y)];
  return px[0] >= 0 && px[1] >= 0 && px[0] < imageW && px[1] < imageH ? px : null;
}

/** Median colour of a (2r+1)² patch around (x, y) of an RGBA image, per channel. */
export function medianColor(rgba: Uint8ClampedArray | Uint8Array, width: number, height: number, x: number, y: number, r = 2): [number, number, number] {
  const ch: number[][] = [[], [], []];
  for (let yy = Math.max(0, y - r); yy <= Math.min(height - 1, y + r); yy++)
    for (let xx = Math.max(0, x - r); xx <= Math.min(width - 1, x + r); xx++) {
      const i = (yy * width + xx) * 4;
      for (let c = 0; c < 3; c++) ch[c]!.push(rgba[i + c]!);
    }
  return ch.map((vals) => {
    vals.sort((a, b) => a - b);
    return vals[(vals.length - 1) >> 1] ?? 0;
  }) as [number, number, number];
}
