import { readFileSync, writeFileSync } from 'node:fs';
import { loadEngine } from '../../web/src/engine/node.ts';
import { decodePhoto, estimateHarness } from '../../web/src/engine/driver.ts';
import { validateHarnessSpec } from '../../web/src/contract/validate.ts';
const [specP, imgP, id, alg] = process.argv.slice(2);
const deps = await loadEngine();
const spec = validateHarnessSpec(JSON.parse(readFileSync(specP!, 'utf8')));
spec.exclude = spec.cables.filter((c) => c.id !== id).map((c) => c.id);
const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(imgP!)));
const out = estimateHarness(deps, photo, spec, { algorithm: (alg as 'bwp') ?? 'bwp', critique: false, pxPerD: 4, debug: true });
const d = out.debug!;
const [w, h] = d.plan.size;
const rgb = new Uint8Array(w * h * 3);
for (let i = 0; i < w * h; i++) if (d.edges[i]) rgb[3 * i + 2] = 90;
const it = d.cables[0]!.iterations[0]!;
for (const [s, n] of it.mask_runs) for (let k = s; k < s + n; k++) { rgb[3 * k] = 255; rgb[3 * k + 1] = 255; rgb[3 * k + 2] = 255; }
for (const p of it.skeleton) { const k = Math.round(p[1]) * w + Math.round(p[0]); rgb[3 * k] = 255; rgb[3 * k + 1] = 0; rgb[3 * k + 2] = 0; }
writeFileSync('/tmp/out/dbg.png', deps.core.encode_png(w, h, rgb));
console.log(JSON.stringify(out.result.cables[0]!.history!.map((h) => [h.problem, h.start_error, h.captured, h.segmented])));
const lines = (it as unknown as { lines: [number, number][][] }).lines;
for (const l of lines) console.log(l.length, JSON.stringify(l[0]), JSON.stringify(l[l.length - 1]));
const S = 3;
const big = new Uint8Array(w * S * h * S * 3);
for (let y = 0; y < h * S; y++) for (let x = 0; x < w * S; x++) { const s = 3 * (Math.floor(y / S) * w + Math.floor(x / S)); const t = 3 * (y * w * S + x); big[t] = rgb[s]! * 0.5; big[t + 1] = rgb[s + 1]! * 0.5; big[t + 2] = rgb[s + 2]! * 0.5; }
const cols = [[255, 0, 0], [0, 255, 0], [255, 255, 0], [0, 255, 255], [255, 0, 255], [255, 128, 0]];
lines.slice(0, Number(process.env.NL ?? 3)).forEach((l, i) => { for (const p of l) { for (let dy = -1; dy <= 1; dy++) for (let dx = -1; dx <= 1; dx++) { const x = Math.round(p[0] * S) + dx, y = Math.round(p[1] * S) + dy; if (x < 0 || y < 0 || x >= w * S || y >= h * S) continue; const t = 3 * (y * w * S + x); big.set(cols[i % 6]!, t); } } });
writeFileSync('/tmp/out/dbg3.png', deps.core.encode_png(w * S, h * S, big));
if (process.env.DUMP) {
  const [x0, x1, y0, y1] = process.env.DUMP.split(',').map(Number) as [number, number, number, number];
  const m = new Uint8Array(w * h);
  for (const [s, n] of it.mask_runs) m.fill(1, s, s + n);
  const sk = new Set(lines[Number(process.env.LINE ?? 1)]!.map((p) => `${Math.round(p[0])},${Math.round(p[1])}`));
  for (let y = y0; y <= y1; y++) { let row = String(y).padStart(4) + ' '; for (let x = x0; x <= x1; x++) row += sk.has(`${x},${y}`) ? 'O' : m[y * w + x] ? '#' : d.edges[y * w + x] ? '.' : ' '; console.log(row); }
}
writeFileSync('/tmp/out/lines.json', JSON.stringify(lines));
