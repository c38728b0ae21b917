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
