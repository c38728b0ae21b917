// Running the command line in-process, and writing mutated specs for it.

import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { main } from '../../web/src/cli/estimate.ts';

export interface CliRun {
  code: number;
  out: string[];
  err: string[];
}

/** The command line's main() with its printed lines captured. */
export async function runCli(args: string[]): Promise<CliRun> {
  const out: string[] = [];
  const err: string[] = [];
  const code = await main(args, (s) => out.push(s), (s) => err.push(s));
  return { code, out, err };
}

/** Writes `spec` changed by `mutate` to `dir/name`; returns the path. */
export function writeMutatedSpec(dir: string, spec: Record<string, unknown>, name: string, mutate: (s: any) => void): string {
  const s = structuredClone(spec);
  mutate(s);
  const p = join(dir, name);
  writeFileSync(p, JSON.stringify(s));
  return p;
}
