// The benchmark's HTML report: the table, accuracy against time per configuration, and
// for every cable that is not correct a crop of the photo with truth and estimate drawn.

import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import type { ResultFile, Vec2 } from '../../web/src/contract/types.ts';
import { sharesCurveText, type EngineDeps } from '../../web/src/engine/driver.ts';
import { contrasting, drawPolyline } from '../../web/src/engine/raster.ts';
import type { LoadedScene } from './run-set.ts';

export interface FailureCrop {
  scene: LoadedScene;
  group: string;
  cableId: string;
  coverage: number;
  precision: number;
  status: string;
  result: ResultFile;
}

interface CellLike {
  mode: string;
  config: string;
  px_per_d: number;
  group: string;
  accuracy: number;
  se: number;
  ms_median: number;
  mean_error_d: number;
  p95_error_d: number;
  cables_correct: number;
  cables: number;
  shared_pairs: number;
  shared_pairs_both_correct: number;
}

const esc = (s: string) => s.replace(/[&<>"]/g, (c) => `&#${c.charCodeAt(0)};`);

function crop(deps: EngineDeps, f: FailureCrop, file: string): void {
  const { photo, truth, harness } = f.scene;
  const t = truth.cables.find((c) => c.id === f.cableId)!.polyline;
  const e = f.result.cables.find((c) => c.id === f.cableId)?.polyline ?? [];
  const all: Vec2[] = [...t, ...e];
  const m = 30;
  const x0 = Math.max(0, Math.floor(Math.min(...all.map((p) => p[0])) - m));
  const y0 = Math.max(0, Math.floor(Math.min(...all.map((p) => p[1])) - m));
  const x1 = Math.min(photo.width - 1, Math.ceil(Math.max(...all.map((p) => p[0])) + m));
  const y1 = Math.min(photo.height - 1, Math.ceil(Math.max(...all.map((p) => p[1])) + m));
  // Downscale big crops so the report stays light.
  const s = Math.min(1, 900 / (x1 - x0 + 1), 600 / (y1 - y0 + 1));
  const w = Math.max(1, Math.floor((x1 - x0 + 1) * s));
  const h = Math.max(1, Math.floor((y1 - y0 + 1) * s));
  const rgb = new Uint8Array(w * h * 3);
  for (let y = 0; y < h; y++)
    for (let x = 0; x < w; x++) {
      const sx = Math.min(photo.width - 1, x0 + Math.floor(x / s));
      const sy = Math.min(photo.height - 1, y0 + Math.floor(y / s));
      for (let k = 0; k < 3; k++) rgb[3 * (y * w + x) + k] = photo.rgb[3 * (sy * photo.width + sx) + k]! * 0.75;
    }
  const map = (p: Vec2): Vec2 => [(p[0] - x0) * s, (p[1] - y0) * s];
  const col = harness.cables.find((c) => c.id === f.cableId)?.color_rgb ?? [255, 255, 255];
  drawPolyline(rgb, w, h, e.map(map), contrasting(col), 3);
  drawPolyline(rgb, w, h, e.map(map), col, 1.8);
  drawPolyline(rgb, w, h, t.map(map), [255, 0, 255], 0.8);
  writeFileSync(file, (deps.core as unknown as { encode_png(w: number, h: number, rgb: Uint8Array): Uint8Array }).encode_png(w, h, rgb));
}

function plot(cells: CellLike[]): string {
  const pts = cells.filter((c) => c.group === 'synthetic');
  const maxT = Math.max(...pts.map((c) => c.ms_median)) * 1.1;
  const W = 640;
  const H = 360;
  const X = (t: number) => 50 + (t / maxT) * (W - 70);
  const Y = (a: number) => H - 30 - a * (H - 50);
  const colors: Record<string, string> = { FWP: '#1f77b4', 'FWP-C': '#2ca02c', BWP: '#ff7f0e', 'BWP-C': '#d62728' };
  let svg = `<svg width="${W}" height="${H}" style="background:#fff;border:1px solid #ccc">`;
  for (let a = 0; a <= 1; a += 0.25) svg += `<line x1="50" x2="${W - 20}" y1="${Y(a)}" y2="${Y(a)}" stroke="#eee"/><text x="10" y="${Y(a) + 4}" font-size="11">${a * 100}%</text>`;
  svg += `<text x="${W / 2}" y="${H - 8}" font-size="12">median ms per harness (synthetic set)</text>`;
  for (const c of pts) {
    const shape = c.mode === 'paper' ? `<rect x="${X(c.ms_median) - 4}" y="${Y(c.accuracy) - 4}" width="8" height="8"` : `<circle cx="${X(c.ms_median)}" cy="${Y(c.accuracy)}" r="5"`;
    svg += `${shape} fill="${colors[c.config]}" fill-opacity="${0.4 + c.px_per_d * 0.15}"><title>${c.mode} ${c.config} ${c.px_per_d} px/D: ${(100 * c.accuracy).toFixed(0)} %, ${c.ms_median.toFixed(0)} ms</title></${c.mode === 'paper' ? 'rect' : 'circle'}>`;
    svg += `<text x="${X(c.ms_median) + 6}" y="${Y(c.accuracy) - 6}" font-size="9">${c.px_per_d}</text>`;
  }
  let lx = 60;
  for (const [k, v] of Object.entries(colors)) {
    svg += `<circle cx="${lx}" cy="14" r="5" fill="${v}"/><text x="${lx + 8}" y="18" font-size="11">${k}</text>`;
    lx += 70;
  }
  svg += `<text x="${lx + 10}" y="18" font-size="11">■ paper ● enhanced; label = px/D</text></svg>`;
  return svg;
}

export function renderReport(deps: EngineDeps, json: { generated: string; per_group: number; first_scene: number }, cells: CellLike[], failures: FailureCrop[], outDir: string): string {
  const failDir = join(outDir, 'failures');
  mkdirSync(failDir, { recursive: true });
  const modes = [...new Set(cells.map((c) => c.mode))];
  const configs = [...new Set(cells.map((c) => c.config))];
  const groups = [...new Set(cells.map((c) => c.group))];
  const pxs = [...new Set(cells.map((c) => c.px_per_d))];
  let html = `<!doctype html><meta charset="utf-8"><title>dlo-shape benchmark</title>
<style>body{font:14px system-ui,sans-serif;margin:24px;max-width:1200px}table{border-collapse:collapse;margin:12px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f4f4f4}.f{display:inline-block;margin:6px;vertical-align:top;font-size:12px}.f img{display:block;max-width:420px;border:1px solid #999}</style>
<h1>dlo-shape: Table 4 reproduced</h1><p>Generated ${esc(json.generated)}; ${json.per_group} synthetic scenes per group (indices ${json.first_scene}–${json.first_scene + json.per_group - 1}${json.first_scene >= 5 ? ', held out: not looked at while the refinements were developed' : ''}). Accuracy is the mean over images of the share of cables strictly correct (coverage and precision ≥ 95 % within one diameter), ± standard error; time is the median per harness, decoding excluded.</p>`;
  for (const mode of modes) {
    html += `<h2>${esc(mode)}</h2><table><tr><th>group</th><th>px/D</th>${configs.map((c) => `<th>${c}</th>`).join('')}</tr>`;
    for (const g of groups)
      for (const px of pxs) {
        html += `<tr><td>${g}</td><td>${px}</td>`;
        for (const c of configs) {
          const k = cells.find((x) => x.mode === mode && x.config === c && x.px_per_d === px && x.group === g);
          html += k ? `<td title="${k.cables_correct}/${k.cables} cables; error mean ${k.mean_error_d.toFixed(2)} D, p95 ${k.p95_error_d.toFixed(2)} D; ${k.shared_pairs} pairs flagged sharing a curve, ${k.shared_pairs_both_correct} of them both correct">${(100 * k.accuracy).toFixed(0)} ± ${(100 * k.se).toFixed(0)} %<br><small>${k.ms_median.toFixed(0)} ms</small></td>` : '<td></td>';
        }
        html += '</tr>';
      }
    html += '</table>';
  }
  html += `<h2>Accuracy against time</h2>${plot(cells)}`;
  html += `<h2>Cables not correct (${esc(modes.at(-1)!)} BWP-C, 4 px/D): ${failures.length}</h2><p>Magenta: truth. Thick line in the cable's colour: estimate.</p>`;
  for (const [i, f] of failures.slice(0, 300).entries()) {
    const file = `${String(i).padStart(3, '0')}-${f.scene.spec.name}-${f.cableId}.png`;
    crop(deps, f, join(failDir, file));
    const label = f.scene.harness.cables.find((c) => c.id === f.cableId)?.label ?? '';
    const shared = f.result.cables.find((c) => c.id === f.cableId)?.shares_curve_with;
    html += `<div class="f"><img src="failures/${file}" loading="lazy"><b>${esc(f.scene.spec.name)} ${esc(f.cableId)} ${esc(label)}</b> (${esc(f.group)}): ${esc(f.status)}, coverage ${(100 * f.coverage).toFixed(0)} %, precision ${(100 * f.precision).toFixed(0)} %${shared ? `; flagged: ${esc(sharesCurveText(shared))}` : ''}</div>`;
  }
  const file = join(outDir, 'report.html');
  writeFileSync(file, html);
  return file;
}
