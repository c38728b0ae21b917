// Scoring a result against ground truth (docs/CONTRACT.md, "Scoring"): with
// τ = D, coverage is the share of the true centreline's length within τ of the
// estimate, precision the share of the estimate's length within τ of the truth;
// a cable is correct when both are at least 0.95.

import type { ResultFile, TruthFile, Vec2 } from './types.ts';

export const CORRECT_SHARE = 0.95;

export interface CableScore {
  id: string;
  coverage: number;
  precision: number;
  correct: boolean;
  /** Distances from the true centreline to the estimate, in D (empty when no estimate). */
  errors_d: number[];
  status: string;
}

export interface ImageScore {
  cables: CableScore[];
  scored: number;
  correct: number;
  accuracy: number;
  mean_error_d: number;
  p95_error_d: number;
}

/** Nearest-segment queries on a polyline through a uniform grid. */
class SegmentIndex {
  private readonly cells = new Map<number, number[]>();
  constructor(
    private readonly pts: Vec2[],
    private readonly cell: number,
  ) {
    for (let i = 0; i + 1 < pts.length; i++) {
      const [a, b] = [pts[i]!, pts[i + 1]!];
      const [x0, x1] = [Math.floor(Math.min(a[0], b[0]) / cell), Math.floor(Math.max(a[0], b[0]) / cell)];
      const [y0, y1] = [Math.floor(Math.min(a[1], b[1]) / cell), Math.floor(Math.max(a[1], b[1]) / cell)];
      for (let x = x0; x <= x1; x++) for (let y = y0; y <= y1; y++) this.bucket(x, y).push(i);
    }
  }
  private key(x: number, y: number) {
    return (x + 32768) * 65536 + (y + 32768);
  }
  private bucket(x: number, y: number) {
    const k = this.key(x, y);
    let b = this.cells.get(k);
    if (!b) this.cells.set(k, (b = []));
    return b;
  }
  /** Distance to the polyline, or Infinity if farther than `limit` (≤ cell). */
  distance(p: Vec2, limit: number): number {
    if (this.pts.length === 1) return Math.hypot(p[0] - this.pts[0]![0], p[1] - this.pts[0]![1]);
    const cx = Math.floor(p[0] / this.cell);
    const cy = Math.floor(p[1] / this.cell);
    let best = Infinity;
    for (let x = cx - 1; x <= cx + 1; x++)
      for (let y = cy - 1; y <= cy + 1; y++)
        for (const i of this.cells.get(this.key(x, y)) ?? []) best = Math.min(best, segDist(p, this.pts[i]!, this.pts[i + 1]!));
    return best <= limit ? best : Infinity;
  }
}

function segDist(p: Vec2, a: Vec2, b: Vec2): number {
  const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
  const l2 = dx * dx + dy * dy;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2)) : 0;
  return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

/** Midpoints of pieces at most `step` long, each with its length. */
function samples(pts: Vec2[], step: number): { p: Vec2; w: number }[] {
  const out: { p: Vec2; w: number }[] = [];
  for (let i = 0; i + 1 < pts.length; i++) {
    const [a, b] = [pts[i]!, pts[i + 1]!];
    const len = Math.hypot(b[0] - a[0], b[1] - a[1]);
    const k = Math.max(1, Math.ceil(len / step));
    for (let j = 0; j < k; j++) {
      const t = (j + 0.5) / k;
      out.push({ p: [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])], w: len / k });
    }
  }
  return out;
}

/** Share of `from`'s length within `tau` of `to`, and the distances (capped at 20 τ for the statistics). */
function within(from: Vec2[], to: Vec2[], tau: number): { share: number; dists: number[] } {
  if (from.length < 2 || to.length === 0) return { share: 0, dists: [] };
  const cap = 20 * tau;
  const index = new SegmentIndex(to, cap);
  let inside = 0;
  let total = 0;
  const dists: number[] = [];
  for (const s of samples(from, tau / 4)) {
    const d = Math.min(index.distance(s.p, cap), cap);
    dists.push(d);
    total += s.w;
    if (d <= tau) inside += s.w;
  }
  return { share: total > 0 ? inside / total : 0, dists };
}

export function percentile(values: number[], q: number): number {
  if (values.length === 0) return NaN;
  const v = [...values].sort((a, b) => a - b);
  return v[Math.min(v.length - 1, Math.floor(q * (v.length - 1)))]!;
}

/** Scores every truth cable not skipped; `dPx` is the cable diameter in pixels (τ = D), or
 *  a cable's own from `ownDiameters` (a spec's `diameter_px`). */
export function scoreResult(result: ResultFile, truth: TruthFile, dPxAll: number, ownDiameters: Record<string, number> = {}): ImageScore {
  const byId = new Map(result.cables.map((c) => [c.id, c]));
  const cables: CableScore[] = [];
  for (const t of truth.cables) {
    if (t.skip) continue;
    const est = byId.get(t.id);
    const dPx = ownDiameters[t.id] ?? dPxAll;
    const poly = est?.polyline ?? [];
    const cov = within(t.polyline, poly, dPx);
    const prec = within(poly, t.polyline, dPx);
    cables.push({
      id: t.id,
      coverage: cov.share,
      precision: prec.share,
      correct: cov.share >= CORRECT_SHARE && prec.share >= CORRECT_SHARE,
      errors_d: poly.length > 1 ? cov.dists.map((d) => d / dPx) : [],
      status: est?.status ?? 'missing',
    });
  }
  const all = cables.flatMap((c) => c.errors_d);
  const correct = cables.filter((c) => c.correct).length;
  return {
    cables,
    scored: cables.length,
    correct,
    accuracy: cables.length ? correct / cables.length : NaN,
    mean_error_d: all.length ? all.reduce((a, b) => a + b, 0) / all.length : NaN,
    p95_error_d: percentile(all, 0.95),
  };
}
