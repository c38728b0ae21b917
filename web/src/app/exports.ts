// Export formats of a result: the contract's JSON and a CSV of every polyline point.

import { isFreeSpec, type AnySpec, type ResultFile } from '../contract/types.ts';

export function resultJson(result: ResultFile): string {
  return JSON.stringify(result, null, 2) + '\n';
}

/** One row per polyline point, in original pixels and in mm. Millimetres are measured from
 *  the first connector corner (free cables: the photo's top-left corner) along the image
 *  axes (x right, y down), scaled by mm_per_px. */
export function resultCsv(result: ResultFile, spec: AnySpec): string {
  const [ox, oy] = isFreeSpec(spec) ? [0, 0] : spec.connector.first_corner;
  const k = result.mm_per_px;
  const rows = ['cable_id,label,status,index,x_px,y_px,x_mm,y_mm'];
  for (const c of result.cables)
    c.polyline.forEach(([x, y], i) => {
      rows.push([csvField(c.id), csvField(c.label ?? ''), c.status, i, fmt(x), fmt(y), fmt((x - ox) * k), fmt((y - oy) * k)].join(','));
    });
  return rows.join('\n') + '\n';
}

const fmt = (v: number) => String(Math.round(v * 1000) / 1000);

function csvField(s: string): string {
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** Offers a file to the user (browser only). */
export function download(name: string, data: Blob | string, type = 'application/octet-stream'): void {
  const blob = typeof data === 'string' ? new Blob([data], { type }) : data;
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
