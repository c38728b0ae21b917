// Per-cable conditions read from the truth (issue 15's list): how many times a cable
// crosses another, and whether it runs touching another over much of its run, of its own
// colour or not. Measured on the truth's centrelines, so they hold whatever the renderer.

import type { TruthFile } from '../../web/src/contract/types.ts';

type Pt = readonly [number, number];

/** Centres this close (diameters) are touching: side by side they lie 1 D apart. */
const TOUCHING_D = 1.25;
/** A cable touches another when it runs beside it over this share of its length or more
 * (issue 15: "touching pairs and chains ... over 30–60 % of their run"). */
const TOUCHING_SHARE = 0.3;
/** Two crossings of one pair closer than this along the cable (diameters) are one. */
const CROSSING_GAP_D = 3;

export interface CableConditions {
  crossings: number;
  touching: 'none' | 'other colour' | 'same colour';
}

function segmentsCross(a: Pt, b: Pt, c: Pt, d: Pt): boolean {
  const o1 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  const o2 = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
  const o3 = (d[0] - c[0]) * (a[1] - c[1]) - (d[1] - c[1]) * (a[0] - c[0]);
  const o4 = (d[0] - c[0]) * (b[1] - c[1]) - (d[1] - c[1]) * (b[0] - c[0]);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

function pointSegmentDist2(p: Pt, a: Pt, b: Pt): number {
  const dx = b[0] - a[0];
  const dy = b[1] - a[1];
  const l2 = dx * dx + dy * dy;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2)) : 0;
  const ex = a[0] + t * dx - p[0];
  const ey = a[1] + t * dy - p[1];
  return ex * ex + ey * ey;
}

/** The polyline thinned to points about `step` apart (the truth holds one every few px). */
function thinned(line: Pt[], step: number): Pt[] {
  const out: Pt[] = line.slice(0, 1);
  for (const p of line.slice(1, -1)) if (Math.hypot(p[0] - out[out.length - 1]![0], p[1] - out[out.length - 1]![1]) >= step) out.push(p);
  if (line.length > 1) out.push(line[line.length - 1]!);
  return out;
}

/** Each truth cable's conditions, keyed by id; `d`: the cable diameter, px. */
export function truthConditions(truth: TruthFile, d: number): Map<string, CableConditions> {
  const cables = truth.cables.map((c) => ({ id: c.id, label: c.label ?? '', line: thinned(c.polyline as Pt[], d / 2) }));
  const out = new Map<string, CableConditions>();
  for (const c of cables) {
    let crossings = 0;
    const touchingBy = new Map<string, number>();
    const arc: number[] = [0];
    for (let i = 1; i < c.line.length; i++) arc.push(arc[i - 1]! + Math.hypot(c.line[i]![0] - c.line[i - 1]![0], c.line[i]![1] - c.line[i - 1]![1]));
    const total = arc[arc.length - 1]! || 1;
    for (const o of cables) {
      if (o === c) continue;
      let last = -Infinity;
      let beside = 0;
      for (let i = 0; i + 1 < c.line.length; i++) {
        let near = false;
        for (let j = 0; j + 1 < o.line.length; j++) {
          if (segmentsCross(c.line[i]!, c.line[i + 1]!, o.line[j]!, o.line[j + 1]!) && arc[i]! - last > CROSSING_GAP_D * d) {
            crossings++;
            last = arc[i]!;
          }
          if (!near && pointSegmentDist2(c.line[i]!, o.line[j]!, o.line[j + 1]!) <= (TOUCHING_D * d) ** 2) near = true;
        }
        if (near) beside += arc[i + 1]! - arc[i]!;
      }
      touchingBy.set(o.id, beside / total);
    }
    const touches = cables.filter((o) => o !== c && (touchingBy.get(o.id) ?? 0) >= TOUCHING_SHARE);
    const touching = touches.some((o) => o.label === c.label) ? 'same colour' : touches.length ? 'other colour' : 'none';
    out.set(c.id, { crossings, touching });
  }
  return out;
}
