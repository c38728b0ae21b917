// Speed benchmark (not a test): every configuration at px/D 2, 3, 4 on each photo,
// median of repeated runs, per stage; decoding is excluded (done once per photo). Then the
// cold one-shot command line per photo (a whole process: start, load, decode, estimate,
// write), the bundled JavaScript beside the TypeScript run through tsx.
// With `--against DIR` (a checkout of other code, built: e.g. `git worktree add DIR REV`,
// node_modules linked, `npm run build:wasm` there), warm BWP-C and FWP-C at 4 px/D run side
// by side, alternating this code and DIR's in one process, with the ratio of medians.
// `--profile` adds this code's milliseconds per stage (the core's `profile.rs`).
// `live`: live mode's tracking (engine/live.ts) on the frames of the bundled video before
// encoding (`synth:video`'s scene, seed 5), one after another as the app follows them; ms per
// frame, and with `--profile` the fast pass's stages; then following the connector alone
// (engine/connector-track.ts) on the same harness slid on the bench.
// `rerun`: Run again on one photo as the app does, its frame prepared once, with a fresh
// engine against one that takes over the last run's memo.
// `--only side,stages,configs,cables,rerun,live,cold` runs those sections alone.
//   npm run bench:speed [-- --runs N --paper --profile --against DIR --only … --out bench-out/speed.json]

import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { validateHarnessSpec, validateSpec } from '../../web/src/contract/validate.ts';
import { BEST_PIPELINE, PAPER_PIPELINE, decodePhoto, estimateHarness, estimateSpec, type Algorithm, type EngineKept, type EstimateOptions } from '../../web/src/engine/driver.ts';
import { loadEngine } from '../../web/src/engine/node.ts';
import { trackFrame } from '../../web/src/engine/live.ts';
import { followConnector, startConnectorTrack, type ConnectorTrack } from '../../web/src/engine/connector-track.ts';
import { frameScene } from '../../web/src/cli/synth-video.ts';
import { renderFrame } from '../helpers/live.ts';
import type { CableResult, HarnessSpec } from '../../web/src/contract/types.ts';

const { values } = parseArgs({ options: { runs: { type: 'string' }, out: { type: 'string' }, paper: { type: 'boolean' }, profile: { type: 'boolean' }, against: { type: 'string' }, only: { type: 'string' } } });
const pipeline = values.paper ? PAPER_PIPELINE : BEST_PIPELINE;
const runs = Number(values.runs ?? 7);
const root = join(import.meta.dirname, '..', '..');
const real = join(root, '..', 'shared', 'data', 'real');
const photos: { name: string; spec: string; image: string }[] = [{ name: 'demo (synthetic)', spec: join(root, 'public/samples/demo.harness.json'), image: join(root, 'public/samples/demo.png') }];
for (const n of ['wh1_pinkblue', 'wh1_multicolor'])
  if (existsSync(join(real, `${n}.jpeg`))) photos.push({ name: n, spec: join(real, `${n}.harness.json`), image: join(real, `${n}.jpeg`) });
  else console.log(`(skipping ${n}: ${real} is not there)`);

const configs: { label: string; algorithm: Algorithm; critique: boolean }[] = [
  { label: 'FWP', algorithm: 'fwp', critique: false },
  { label: 'FWP-C', algorithm: 'fwp', critique: true },
  { label: 'BWP', algorithm: 'bwp', critique: false },
  { label: 'BWP-C', algorithm: 'bwp', critique: true },
];
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;

const SECTIONS = ['side', 'stages', 'configs', 'cables', 'rerun', 'live', 'cold'] as const;
const only = new Set(values.only ? values.only.split(',') : SECTIONS);
for (const o of only) if (!(SECTIONS as readonly string[]).includes(o)) throw new Error(`--only: unknown section ${o} (known: ${SECTIONS.join(', ')})`);
const deps = await loadEngine();
const warm = [
  { label: 'BWP-C', algorithm: 'bwp' as Algorithm, critique: true, pxPerD: 4, pipeline },
  { label: 'FWP-C', algorithm: 'fwp' as Algorithm, critique: true, pxPerD: 4, pipeline },
];
const sideBySide: Record<string, unknown>[] = [];
if (values.against && only.has('side')) {
  // The other code's own driver and engine (its TypeScript and its WASM), the same photos.
  const dir = resolve(values.against);
  const other = (await import(join(dir, 'web/src/engine/driver.ts'))) as typeof import('../../web/src/engine/driver.ts');
  const otherDeps = await ((await import(join(dir, 'web/src/engine/node.ts'))) as typeof import('../../web/src/engine/node.ts')).loadEngine();
  console.log(`side by side, warm, median of ${runs} alternating runs, ms per harness: this code against ${dir}`);
  console.log(`${'photo'.padEnd(18)} ${'config'.padEnd(6)} ${'this'.padStart(8)} ${'against'.padStart(8)}  ratio`);
  for (const p of photos) {
    const spec = validateHarnessSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
    const bytes = new Uint8Array(readFileSync(p.image));
    const [mine, theirs] = [decodePhoto(deps.core, bytes), other.decodePhoto(otherDeps.core, bytes)];
    for (const c of warm) {
      const a: number[] = [];
      const b: number[] = [];
      const { pipeline: _p, label: _l, ...opts } = c;
      for (let i = 0; i <= runs; i++) {
        const ta = estimateHarness(deps, mine, spec, c).result.elapsed_ms;
        const tb = other.estimateHarness(otherDeps, theirs, spec, values.paper ? { ...opts, pipeline: other.PAPER_PIPELINE } : opts).result.elapsed_ms;
        if (i > 0) a.push(ta), b.push(tb); // the first of each is the warm-up
      }
      const row = { photo: p.name, config: c.label, ms: median(a), against_ms: median(b), speedup: median(b) / median(a) };
      sideBySide.push(row);
      console.log(`${p.name.padEnd(18)} ${c.label.padEnd(6)} ${row.ms.toFixed(1).padStart(8)} ${row.against_ms.toFixed(1).padStart(8)}  ×${row.speedup.toFixed(2)}`);
    }
  }
  console.log('');
}
const stageRows: Record<string, unknown>[] = [];
if (values.profile && only.has('stages')) {
  console.log(`per stage, warm, median of ${runs} runs, ms (preprocessing in opencv.js, then the core's stages; profile.rs)`);
  for (const p of photos) {
    const spec = validateHarnessSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
    const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(p.image)));
    for (const c of warm) {
      const by: Record<string, number[]> = {};
      for (let i = 0; i <= runs; i++) {
        const r = estimateHarness(deps, photo, spec, { ...c, profile: true }).result;
        if (i > 0) for (const [k, v] of Object.entries({ total: r.elapsed_ms, ...r.timings_ms })) (by[k] ??= []).push(v);
      }
      const row = Object.fromEntries(Object.entries(by).map(([k, v]) => [k, median(v)]));
      stageRows.push({ photo: p.name, config: c.label, ...row });
      console.log(`${p.name} ${c.label}: ${Object.entries(row).filter(([, v]) => v >= 0.05).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')}`);
    }
  }
  console.log('');
}
const rows: Record<string, unknown>[] = [];
if (only.has('configs')) {
  console.log(`median of ${runs} runs, ms per harness (decoding excluded), ${values.paper ? 'paper' : 'default (every refinement)'} mode; Node ${process.version}`);
  console.log(`${'photo'.padEnd(18)} ${'config'.padEnd(6)} px/D  cables  total   preprocess  cables   ratio`);
  for (const p of photos) {
    const spec = validateHarnessSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
    const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(p.image)));
    const n = spec.cables.length - (spec.exclude?.length ?? 0);
    const group: Record<string, unknown>[] = [];
    for (const pxPerD of [2, 3, 4])
      for (const c of configs) {
        const total: number[] = [];
        const pre: number[] = [];
        const cab: number[] = [];
        estimateHarness(deps, photo, spec, { ...c, pxPerD, pipeline }); // warm-up
        for (let i = 0; i < runs; i++) {
          const r = estimateHarness(deps, photo, spec, { ...c, pxPerD, pipeline }).result;
          total.push(r.elapsed_ms);
          pre.push(r.timings_ms!.preprocess!);
          cab.push(r.timings_ms!.cables!);
        }
        group.push({ photo: p.name, config: c.label, px_per_d: pxPerD, cables: n, total_ms: median(total), preprocess_ms: median(pre), cables_ms: median(cab) });
      }
    const fastest = Math.min(...group.map((g) => g.total_ms as number));
    for (const g of group) {
      g.ratio = (g.total_ms as number) / fastest;
      console.log(
        `${String(g.photo).padEnd(18)} ${String(g.config).padEnd(6)} ${String(g.px_per_d).padStart(4)}  ${String(g.cables).padStart(6)}  ${(g.total_ms as number).toFixed(1).padStart(6)}  ${(g.preprocess_ms as number).toFixed(1).padStart(10)}  ${(g.cables_ms as number).toFixed(1).padStart(6)}  ${(g.ratio as number).toFixed(1).padStart(6)}`,
      );
    }
    rows.push(...group);
  }
}
// Per cable and per 1000 px of cable (issue 16): a free cable beside a harness cable, at
// 4 px/D with the critique, the cables' own length being their estimated polylines'.
const length = (pl: [number, number][]) => pl.slice(1).reduce((acc, q, i) => acc + Math.hypot(q[0] - pl[i]![0], q[1] - pl[i]![1]), 0);
const perCable: Record<string, unknown>[] = [];
if (only.has('cables')) {
  console.log(`\nper cable, 4 px/D with the critique, median of ${runs} runs (propagation, fit, critique; not the photo's preprocessing)`);
  console.log(`${'photo'.padEnd(28)} cables  ms/cable  ms per 1000 px of cable`);
  const freeDemo = { name: 'free-demo (free cables)', spec: join(root, 'public/samples/free-demo.harness.json'), image: join(root, 'public/samples/free-demo.png') };
  for (const p of [...photos, freeDemo]) {
    const spec = validateSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
    const photo = decodePhoto(deps.core, new Uint8Array(readFileSync(p.image)));
    const opts = { algorithm: 'bwp' as Algorithm, critique: true, pxPerD: 4, pipeline };
    estimateSpec(deps, photo, spec, opts); // warm-up
    const cab: number[] = [];
    let px = 0;
    let n = 0;
    for (let i = 0; i < runs; i++) {
      const r = estimateSpec(deps, photo, spec, opts).result;
      cab.push(r.timings_ms!.cables!);
      n = r.cables.length;
      px = r.cables.reduce((acc, c) => acc + length(c.polyline), 0);
    }
    const ms = median(cab);
    perCable.push({ photo: p.name, cables: n, ms_per_cable: ms / n, ms_per_1000_px: (ms / px) * 1000 });
    console.log(`${p.name.padEnd(28)} ${String(n).padStart(6)}  ${(ms / n).toFixed(1).padStart(8)}  ${((ms / px) * 1000).toFixed(1).padStart(8)}`);
  }
}
// Run again on one photo, as the app's worker does: its prepared frame reused, and with it
// or without the last run's engine, whose memo the new one takes over (`EngineKept`).
const rerun: Record<string, unknown>[] = [];
if (only.has('rerun')) {
  console.log(`\nrun again on the same photo, BWP-C 4 px/D, the frame prepared once; median of ${runs}, ms`);
  console.log(`${'photo'.padEnd(28)} ${'fresh engine'.padStart(14)} ${'memo taken over'.padStart(16)}`);
  for (const p of photos) {
    const photo = decodePhoto(deps.core, readFileSync(p.image));
    const spec = validateHarnessSpec(JSON.parse(readFileSync(p.spec, 'utf8')));
    const opts: EstimateOptions = { ...warm[0]!, prepared: new Map() };
    const kept: EngineKept = {};
    const time = (o: EstimateOptions) => {
      const t = performance.now();
      estimateHarness(deps, photo, spec, o);
      return performance.now() - t;
    };
    time({ ...opts, kept }); // prepares the frame and fills the first memo
    const fresh: number[] = [];
    const taken: number[] = [];
    for (let i = 0; i < runs; i++) {
      fresh.push(time(opts));
      taken.push(time({ ...opts, kept }));
    }
    kept.engine?.free();
    rerun.push({ photo: p.name, fresh_ms: median(fresh), memo_ms: median(taken) });
    console.log(`${p.name.padEnd(28)} ${median(fresh).toFixed(1).padStart(14)} ${median(taken).toFixed(1).padStart(16)}`);
  }
}
const live: Record<string, unknown> = {};
if (only.has('live')) {
  const n = 60;
  let spec: HarnessSpec | undefined;
  const frames = Array.from({ length: n }, (_, k) => {
    const { photo, harness } = renderFrame(deps.core, { ...frameScene({}, k, n), seed: 5 });
    spec ??= harness;
    return photo;
  });
  const perFrame: number[] = [];
  const stages: Record<string, number[]> = {};
  let again = 0;
  for (let i = 0; i <= runs; i++) {
    let previous: Map<string, CableResult> | null = null;
    let connector: ConnectorTrack | null = null;
    for (const frame of frames) {
      const t = performance.now();
      const tracked = trackFrame(deps, frame, spec!, { algorithm: 'bwp', critique: true, pxPerD: 4, pipeline, profile: values.profile }, previous, connector);
      const ms = performance.now() - t;
      previous = new Map(tracked.output.result.cables.map((c) => [c.id, c]));
      connector = tracked.connector;
      if (i === 0) continue; // the first pass warms up
      perFrame.push(ms);
      if (tracked.lost.length) again++;
      for (const [k, v] of Object.entries(tracked.output.result.timings_ms ?? {})) (stages[k] ??= []).push(v);
    }
  }
  Object.assign(live, { frames: n, ms_per_frame: median(perFrame), frames_with_a_cable_again: again / runs, ...(values.profile ? { fast_pass_stages: Object.fromEntries(Object.entries(stages).map(([k, v]) => [k, median(v)])) } : {}) });
  console.log(`\nlive tracking in Node, the bundled video's ${n} frames before encoding, BWP-C 4 px/D, ${runs} passes: median ${median(perFrame).toFixed(1)} ms per frame, ${(again / runs).toFixed(0)} frames per pass with a cable estimated again`);
  if (values.profile) console.log(`  the fast pass per stage (medians over frames, ms): ${Object.entries(live.fast_pass_stages as Record<string, number>).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')}`);
  // Following the connector alone, on the same harness slid on the bench (`slide_mm` 16).
  const slid = Array.from({ length: n }, (_, k) => renderFrame(deps.core, { ...frameScene({ slide_mm: 16 }, k, n), seed: 5 }));
  const follow: number[] = [];
  for (let i = 0; i <= runs; i++) {
    let track = startConnectorTrack(deps.cv, slid[0]!.photo, slid[0]!.harness)!;
    for (const { photo } of slid.slice(1)) {
      const t = performance.now();
      track = followConnector(deps.cv, photo, track, slid[0]!.harness);
      if (i > 0) follow.push(performance.now() - t);
    }
  }
  live.connector_follow_ms = median(follow);
  console.log(`  following the connector alone (the same harness slid 16 mm over the video): median ${median(follow).toFixed(2)} ms per frame`);
}
// Cold one-shot runs: each a fresh process, so nothing is warm but the OS file cache.
const cold: Record<string, unknown>[] = [];
if (only.has('cold')) {
  spawnSync('bash', ['scripts/build-cli.sh', '--if-stale'], { cwd: root, stdio: 'inherit' });
  const tmp = mkdtempSync(join(tmpdir(), 'dlo-speed-'));
  const launchers: [string, string, string[]][] = [
    ['node build/cli/estimate.mjs', 'node', [join(root, 'build/cli/estimate.mjs')]],
    ['tsx web/src/cli/estimate.ts', join(root, 'node_modules/.bin/tsx'), [join(root, 'web/src/cli/estimate.ts')]],
  ];
  console.log(`\ncold one-shot command line, whole process, median of ${runs} runs, ms (BWP-C 4 px/D${values.paper ? ', --paper' : ''})`);
  console.log(`${'photo'.padEnd(18)} ${launchers.map(([l]) => l.padStart(28)).join(' ')}   ratio`);
  for (const p of photos) {
    const ms = launchers.map(([, cmd, pre]) => {
      const times: number[] = [];
      for (let i = 0; i < runs; i++) {
        const t = performance.now();
        const r = spawnSync(cmd, [...pre, '--spec', p.spec, '--image', p.image, '--out', join(tmp, 'r.json'), ...(values.paper ? ['--paper'] : [])], { cwd: root, encoding: 'utf8' });
        if (r.status !== 0) throw new Error(`${cmd} failed: ${r.stderr}`);
        times.push(performance.now() - t);
      }
      return median(times);
    });
    cold.push({ photo: p.name, ...Object.fromEntries(launchers.map(([l], i) => [l, ms[i]])) });
    console.log(`${p.name.padEnd(18)} ${ms.map((m) => m.toFixed(0).padStart(28)).join(' ')}   ${(ms[1]! / ms[0]!).toFixed(2)}`);
  }
}
const out = values.out ?? join(root, 'bench-out', 'speed.json');
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify({ runs, node: process.version, side_by_side: sideBySide, stages: stageRows, rows, per_cable: perCable, rerun, live, cold }, null, 1));
console.log(`wrote ${out}`);
