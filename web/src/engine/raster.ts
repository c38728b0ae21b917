// Drawing polylines into an RGB buffer, for overlay PNGs made without a canvas
// (command line, benchmark report).

import type { Vec2 } from '../contract/types.ts';

export function drawPolyline(rgb: Uint8Array, width: number, height: number, pts: Vec2[], color: [number, number, number], radius: number): void {
  const r2 = radius * radius;
  const plot = (cx: number, cy: number) => {
    for (let y = Math.floor(cy - radius); y <= Math.ceil(cy + radius); y++)
      for (let x = Math.floor(cx - radius); x <= Math.ceil(cx + radius); x++) {
        if (x < 0 || y < 0 || x >= width || y >= height || (x - cx) ** 2 + (y - cy) ** 2 > r2) continue;
        const i = 3 * (y * width + x);
        rgb[i] = color[0];
        rgb[i + 1] = color[1];
        rgb[i + 2] = color[2];
      }
  };
  for (let i = 0; i + 1 < pts.length; i++) {
    const [a, b] = [pts[i]!, pts[i + 1]!];
    const n = Math.max(1, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / Math.max(0.5, radius / 2)));
    for (let j = 0; j <= n; j++) plot(a[0] + ((b[0] - a[0]) * j) / n, a[1] + ((b[1] - a[1]) * j) / n);
  }
  if (pts.length === 1) plot(pts[0]![0], pts[0]![1]);
}

/** A colour that stands out against `c` (black or white). */
export function contrasting(c: [number, number, number]): [number, number, number] {
  return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2] > 128 ? [0, 0, 0] : [255, 255, 255];
}
