// The bundled demo is made by the project's own generator: regenerating it gives the same files.

import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { expect, it } from 'vitest';
import { writeScene } from '../web/src/cli/synth.ts';

it('public/samples/demo.* is exactly what the generator renders from its recorded seed and config', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'dlo-demo-'));
  await writeScene(dir, 'demo', { seed: 11, n_cables: 10, background: 'blocks', clutter: 2, width: 1400, height: 900 });
  for (const f of ['demo.png', 'demo.harness.json', 'demo.truth.json'])
    expect(readFileSync(join(dir, f)).equals(readFileSync(join('public/samples', f))), f).toBe(true);
});

it('public/samples/free-demo.* (free cables, issue 16) is exactly what the generator renders from its recorded seed and config', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'dlo-free-demo-'));
  await writeScene(dir, 'free-demo', { seed: 25, width: 1200, height: 800, n_cables: 5, diameter_px: 12, loops: 1, u_turns: 0.6, from_border: 0.2, background: 'homogeneous', repeated_colors: true }, undefined, 'free');
  for (const f of ['free-demo.png', 'free-demo.harness.json', 'free-demo.truth.json'])
    expect(readFileSync(join(dir, f)).equals(readFileSync(join('public/samples', f))), f).toBe(true);
});
