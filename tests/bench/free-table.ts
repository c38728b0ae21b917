// The free-cable table (issue 16): cables strictly correct by group, number of cables,
// crossings with other cables, self-crossings and end; the `ok` share; time per cable.
// Printed by `npm run bench:free` and, beside Table 4, by `npm run bench`.

import { BEST_PIPELINE, PAPER_PIPELINE, type EngineDeps } from '../../web/src/engine/driver.ts';
import { estimateAndScoreFree, freeSet, loadFreeScene } from './free-set.ts';

export interface FreeTable {
  lines: string[];
  /** One record per cable: scene, id, correct, status, coverage, precision, the truth's conditions. */
  records: Record<string, unknown>[];
  correct: number;
  cables: number;
}

export async function freeTable(deps: EngineDeps, dir: string, first: number, perGroup: number, opts: { critique: boolean; paper?: boolean }): Promise<FreeTable> {
  const tally = new Map<string, [number, number]>();
  const count = (key: string, ok: boolean) => {
    const t = tally.get(key) ?? [0, 0];
    tally.set(key, [t[0] + (ok ? 1 : 0), t[1] + 1]);
  };
  const records: Record<string, unknown>[] = [];
  let ms = 0;
  let cables = 0;
  let okCables = 0;
  let okRight = 0;
  for (const s of freeSet(perGroup, first)) {
    const sc = await loadFreeScene(deps, dir, s);
    const { result, score } = estimateAndScoreFree(deps, sc, { algorithm: 'fwp', critique: opts.critique, pxPerD: 4, pipeline: opts.paper ? PAPER_PIPELINE : BEST_PIPELINE });
    const n = sc.truth.cables.length;
    for (const k of score.cables) {
      const t = sc.truth.cables.find((c) => c.id === k.id) as unknown as { crossings: number; self_crossings: number; end_hidden: boolean; leaves_photo: boolean };
      const band = (v: number) => (v === 0 ? '0' : v <= 2 ? '1–2' : '3 or more');
      for (const key of [
        'all',
        `group: ${s.group}`,
        `cables in the photo: ${n <= 2 ? '1–2' : n <= 5 ? '3–5' : '6–10'}`,
        `crossings with other cables: ${band(t.crossings)}`,
        `self-crossings: ${band(t.self_crossings)}`,
        `end: ${t.end_hidden ? 'hidden under another cable' : t.leaves_photo ? 'leaves the photo' : 'visible'}`,
      ])
        count(key, k.correct);
      if (k.status === 'ok') {
        okCables++;
        if (k.correct) okRight++;
      }
      const c = result.cables.find((r) => r.id === k.id);
      const last = c?.history?.at(-1);
      records.push({ scene: s.name, id: k.id, correct: k.correct, status: k.status, coverage: k.coverage, precision: k.precision, unsupported_share: c?.unsupported_share, iterations: c?.iterations, mp: last?.mp, line_likelihood: last?.line_likelihood, junctions: c?.junctions, crossings: t.crossings, self_crossings: t.self_crossings, end_hidden: t.end_hidden, leaves_photo: t.leaves_photo });
    }
    ms += result.timings_ms?.cables ?? 0;
    cables += result.cables.length;
  }
  const lines = [`free-cable scenes ${first}–${first + perGroup - 1} of each group, FWP along the tangent${opts.critique ? ' with the critique' : ''}${opts.paper ? ', --paper' : ''}, 4 px/D: cables strictly correct`];
  for (const [k, [ok, all]] of [...tally].sort((a, b) => (a[0] === 'all' ? -1 : b[0] === 'all' ? 1 : a[0].localeCompare(b[0]))))
    lines.push(`${k.padEnd(44)} ${`${ok}/${all}`.padStart(9)} ${((100 * ok) / all).toFixed(1).padStart(6)} %`);
  lines.push(`cables reported ok: ${okCables}, right ${okCables ? ((100 * okRight) / okCables).toFixed(1) : '–'} % of the time`);
  lines.push(`time per cable (propagation, fit, critique; not the per-photo preprocessing): ${(ms / Math.max(1, cables)).toFixed(1)} ms`);
  const all = tally.get('all') ?? [0, 0];
  return { lines, records, correct: all[0], cables: all[1] };
}
