// Command line: estimate one photo, or every photo of a folder with its *.harness.json.
//   npm run estimate -- --spec X.harness.json --image photo.jpg --out X.result.json
//        [--algorithm fwp|bwp] [--critique|--no-critique] [--px-per-d N] [--score X.truth.json] [--overlay X.png]
//   npm run estimate -- --batch DIR [--out-dir DIR] [...]
// Bad input prints one line naming the problem and exits non-zero; never a trace. No
// output ever replaces an input, and every output appears whole or not at all.

import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { isFreeSpec, type AnySpec, type HarnessSpec, type ResultFile, type Vec2 } from '../contract/types.ts';
import { scoreResult, type ImageScore } from '../contract/scoring.ts';
import { parseJson, validateSpec, validateTruth } from '../contract/validate.ts';
import { checkOptions, PAPER_PIPELINE, REFINEMENTS, decodePhoto, errorMessage, estimateSpec, sharesCurveText, type Algorithm, type EngineDeps, type EstimateOptions } from '../engine/driver.ts';
import { loadEngine } from '../engine/node.ts';
import { contrasting, drawPolyline } from '../engine/raster.ts';
import { insertViaPoint, mmPerPx, PX_PER_D_MAX, PX_PER_D_MIN } from '../engine/preprocess.ts';
import { fsMessage, insideFolder, refuseOverwritingInputs, runWhenScript, terminalLine, writeFileAtomic } from './files.ts';

export class UsageError extends Error {
  constructor(
    message: string,
    /** Print the usage text after the message. */
    readonly withUsage = false,
  ) {
    super(message);
  }
}

const USAGE = `usage: npm run estimate -- --spec X.harness.json --image photo.jpg --out X.result.json
         [--algorithm fwp|bwp] [--critique|--no-critique] [--px-per-d 2..8] [--score X.truth.json] [--overlay out.png]
         [--canny LOW,HIGH] [--params '{"thr1": 60, "thr2": 1.5, "thr3": 1}']
         [--paper]                      the paper's method (default: the full pipeline, every refinement)
         [--without a,b]                the full pipeline without some refinements and those refining them (ablation; docs/refinements.md)
         [--via ID:X,Y ...]             cable ID passes through pixel (X, Y) (the spec's via_px, added in memory; repeatable)
       npm run estimate -- --batch DIR [--out-dir DIR] [same options]`;

function readBytes(path: string, what: string): Buffer {
  if (!existsSync(path)) throw new UsageError(`${what} not found: ${path}`);
  if (statSync(path).isDirectory()) throw new UsageError(`${what} is a folder, not a file: ${path}`);
  try {
    return readFileSync(path);
  } catch (e) {
    throw new UsageError(fsMessage(e, `cannot read the ${what}`, path));
  }
}

const readText = (path: string, what: string) => readBytes(path, what).toString('utf8');

/** A harness spec, or a free-cable spec (no connector). */
function readSpec(path: string): AnySpec {
  return validateSpec(parseJson(readText(path, 'spec'), basename(path)));
}

/** The smallest cable diameter of either kind of spec, in the photo's pixels. */
function diameterPx(spec: AnySpec): number {
  return isFreeSpec(spec) ? spec.cable_diameter_px! : spec.cable_diameter_mm / mmPerPx(spec);
}

function options(values: Record<string, unknown>): EstimateOptions {
  const algorithm = (values.algorithm as string | undefined) ?? 'bwp';
  if (algorithm !== 'fwp' && algorithm !== 'bwp') throw new UsageError(`--algorithm must be fwp or bwp, got "${algorithm}"`);
  const raw = (values['px-per-d'] as string | undefined) ?? '4';
  const pxPerD = Number(raw);
  if (!Number.isFinite(pxPerD) || raw.trim() === '') throw new UsageError(`--px-per-d must be a number, got "${raw}"`);
  if (pxPerD < PX_PER_D_MIN || pxPerD > PX_PER_D_MAX) throw new UsageError(`--px-per-d must be between ${PX_PER_D_MIN} and ${PX_PER_D_MAX}, got ${pxPerD}`);
  if (values.critique && values['no-critique']) throw new UsageError('give --critique or --no-critique, not both');
  const opts: EstimateOptions = { algorithm: algorithm as Algorithm, critique: !values['no-critique'], pxPerD };
  // `--enhanced` is accepted for old scripts: it names what is now the default.
  if (values.paper && (values.without !== undefined || values.enhanced)) throw new UsageError('--paper is the paper\'s method: give it without --without and --enhanced');
  if (values.paper) opts.pipeline = PAPER_PIPELINE;
  if (values.without !== undefined) {
    const names = String(values.without).split(',').filter(Boolean);
    const unknown = names.find((n) => !(REFINEMENTS as readonly string[]).includes(n));
    if (unknown !== undefined) throw new UsageError(`--without: "${unknown}" is not a refinement (known: ${REFINEMENTS.join(', ')})`);
    opts.without = names;
  }
  if (values.canny !== undefined) {
    const parts = String(values.canny).split(',');
    const [low, high] = parts.map((v) => (v.trim() === '' ? NaN : Number(v)));
    if (parts.length !== 2 || !Number.isFinite(low) || !Number.isFinite(high)) throw new UsageError(`--canny must be LOW,HIGH (two numbers), got "${String(values.canny)}"`);
    opts.canny = { low: low!, high: high! };
  }
  if (values.params !== undefined) {
    let p: unknown;
    try {
      p = JSON.parse(String(values.params));
    } catch {
      throw new UsageError(`--params must be JSON such as '{"thr1": 70}', got "${String(values.params)}"`);
    }
    if (typeof p !== 'object' || p === null || Array.isArray(p)) throw new UsageError('--params must be a JSON object');
    opts.params = p as EstimateOptions['params'];
  }
  try {
    checkOptions(opts);
  } catch (e) {
    throw new UsageError(`--${errorMessage(e).replace(/^params\./, 'params: ')}`);
  }
  return opts;
}

function summaryLine(result: ResultFile, score?: ImageScore): string {
  const ok = result.cables.filter((c) => c.status === 'ok').length;
  const unc = result.cables.filter((c) => c.status === 'uncertain').length;
  const failed = result.cables.filter((c) => c.status === 'failed').length;
  const sharing = result.cables.filter((c) => c.shares_curve_with).length;
  let s = `${result.cables.length} cables: ${ok} ok, ${unc} uncertain, ${failed} failed${sharing ? ` (${sharing} sharing a curve with a cable of their colour)` : ''} in ${result.elapsed_ms.toFixed(1)} ms`;
  if (score) s += `; correct ${score.correct}/${score.scored} (${(100 * score.accuracy).toFixed(0)} %), mean error ${score.mean_error_d.toFixed(2)} D`;
  return s;
}

export interface RunOne {
  result: ResultFile;
  score?: ImageScore;
}

/** `--via ID:X,Y` values as (cable id, point) pairs. */
export function parseVia(values: string[]): [string, Vec2][] {
  return values.map((v) => {
    const m = /^(.+):\s*(-?[\d.]+(?:e-?\d+)?)\s*,\s*(-?[\d.]+(?:e-?\d+)?)$/.exec(v);
    const p: Vec2 | null = m ? [Number(m[2]), Number(m[3])] : null;
    if (!m || !p || !p.every(Number.isFinite)) throw new UsageError(`--via must be ID:X,Y (a cable id and a pixel), got "${v}"`);
    return [m[1]!, p];
  });
}

/** `spec` with each `via` point inserted into its cable's `via_px` where the cable passes it. */
export function withVia<S extends AnySpec>(spec: S, via: [string, Vec2][]): S {
  if (via.length === 0) return spec;
  if (isFreeSpec(spec)) throw new UsageError('--via: via points are for harness cables; a free cable is followed from its start_px (this spec has no connector)');
  const out: HarnessSpec = structuredClone(spec as HarnessSpec);
  for (const [id, p] of via) {
    const c = out.cables.find((k) => k.id === id);
    if (!c) throw new UsageError(`--via: "${id}" is not a cable of the spec (its ids: ${out.cables.map((k) => k.id).join(', ')})`);
    c.via_px = insertViaPoint(out, c.via_px ?? [], p);
  }
  return out as S;
}

export function runOne(deps: EngineDeps, specPath: string, imagePath: string, opts: EstimateOptions, truthPath?: string, overlayPath?: string, via: [string, Vec2][] = []): RunOne {
  const spec = withVia(readSpec(specPath), via);
  const photo = decodePhoto(deps.core, new Uint8Array(readBytes(imagePath, 'image')));
  const { result } = estimateSpec(deps, photo, spec, opts);
  if (spec.image === undefined) result.image = basename(imagePath);
  let score: ImageScore | undefined;
  if (truthPath) {
    const truth = validateTruth(parseJson(readText(truthPath, 'truth'), basename(truthPath)));
    const own = isFreeSpec(spec) ? Object.fromEntries(spec.cables.filter((c) => c.diameter_px !== undefined).map((c) => [c.id, c.diameter_px!])) : {};
    score = scoreResult(result, truth, diameterPx(spec), own);
  }
  if (overlayPath) {
    const rgb = new Uint8Array(photo.rgb);
    const r = Math.max(1.5, diameterPx(spec) / 5);
    for (const c of result.cables) {
      const col = (spec.cables as { id: string; color_rgb: [number, number, number] }[]).find((s) => s.id === c.id)!.color_rgb;
      drawPolyline(rgb, photo.width, photo.height, c.polyline, contrasting(col), r + 1.5);
      drawPolyline(rgb, photo.width, photo.height, c.polyline, col, r);
    }
    writeFileAtomic(overlayPath, deps.core.encode_png(photo.width, photo.height, rgb));
  }
  return score ? { result, score } : { result };
}

function writeResult(path: string, result: ResultFile) {
  writeFileAtomic(path, JSON.stringify(result, null, 1) + '\n');
}

export interface Job {
  spec: string;
  image: string;
  truth?: string;
  name: string;
  /** Why this job cannot run (reported on its line; the batch goes on). */
  problem?: string;
}

/** Every `*.harness.json` in `dir` with its image: the one its `image` field names (inside
 *  `dir` only), else the photo of the same name beside it. */
export function findJobs(dir: string): Job[] {
  if (!existsSync(dir) || !statSync(dir).isDirectory()) throw new UsageError(`--batch needs a folder, got ${dir}`);
  const files = readdirSync(dir);
  const jobs: Job[] = [];
  for (const f of files.filter((f) => f.endsWith('.harness.json')).sort()) {
    const name = f.slice(0, -'.harness.json'.length);
    const sameName = files.find((g) => g !== f && g.startsWith(name + '.') && /\.(jpe?g|png|webp)$/i.test(g));
    let declared: unknown;
    try {
      declared = (JSON.parse(readFileSync(join(dir, f), 'utf8').replace(/^\uFEFF/, '')) as { image?: unknown }).image;
    } catch {
      /* reported when the spec is read */
    }
    const truth = files.includes(`${name}.truth.json`) ? join(dir, `${name}.truth.json`) : undefined;
    const job: Job = { spec: join(dir, f), image: sameName ? join(dir, sameName) : join(dir, `${name}.(jpg|png|webp)`), name, ...(truth ? { truth } : {}) };
    if (typeof declared === 'string' && declared !== '') {
      job.image = resolve(dir, declared);
      if (!insideFolder(dir, job.image)) job.problem = `image: "${declared}" is outside the batch folder; a batch reads only the folder's own files`;
      else if (!existsSync(job.image)) job.problem = `image not found: ${job.image} (named by the spec's image field)`;
    } else if (!sameName) job.problem = `image not found: no ${name}.jpg, .jpeg, .png or .webp beside ${f}, and the spec names no image`;
    jobs.push(job);
  }
  return jobs;
}

/** The options that take a value: `--px-per-d -4` passes "-4" to be refused by range, not
 *  read as an unknown flag. */
const VALUE_OPTIONS = ['spec', 'image', 'out', 'batch', 'out-dir', 'algorithm', 'px-per-d', 'canny', 'without', 'params', 'score', 'overlay'];

function joinNegativeValues(argv: string[]): string[] {
  const out: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i]!;
    const next = argv[i + 1];
    if (VALUE_OPTIONS.includes(a.replace(/^--/, '')) && a.startsWith('--') && next !== undefined && /^-[\d.]/.test(next)) {
      out.push(`${a}=${next}`);
      i++;
    } else out.push(a);
  }
  return out;
}

export async function main(argv: string[], rawLog: (s: string) => void = console.log, rawLogErr: (s: string) => void = console.error): Promise<number> {
  // Every printed line is one terminal line: ids, labels and file names from the user's
  // files cannot move the cursor, colour the terminal or start a forged line. Only the
  // usage text, which is ours, spans lines.
  const log = (s: string) => rawLog(terminalLine(s));
  const logErr = (s: string) => rawLogErr(terminalLine(s));
  const usage = (print: (s: string) => void) => USAGE.split('\n').forEach((l) => print(l));
  let values: Record<string, unknown>;
  try {
    ({ values } = parseArgs({
      args: joinNegativeValues(argv),
      options: {
        spec: { type: 'string' },
        image: { type: 'string' },
        out: { type: 'string' },
        batch: { type: 'string' },
        'out-dir': { type: 'string' },
        algorithm: { type: 'string' },
        critique: { type: 'boolean' },
        'no-critique': { type: 'boolean' },
        'px-per-d': { type: 'string' },
        canny: { type: 'string' },
        enhanced: { type: 'boolean' },
        paper: { type: 'boolean' },
        without: { type: 'string' },
        params: { type: 'string' },
        score: { type: 'string' },
        overlay: { type: 'string' },
        via: { type: 'string', multiple: true },
        help: { type: 'boolean', short: 'h' },
      },
      strict: true,
    }));
  } catch (e) {
    logErr(`error: ${errorMessage(e)}`);
    usage(rawLogErr);
    return 2;
  }
  if (values.help) {
    usage(rawLog);
    return 0;
  }
  try {
    const opts = options(values);
    const via = parseVia((values.via as string[] | undefined) ?? []);
    if (values.batch) {
      if (via.length) throw new UsageError('--via names cables of one spec: give it with --spec, not --batch');
      const dir = values.batch as string;
      const jobs = findJobs(dir);
      if (jobs.length === 0) throw new UsageError(`no *.harness.json in ${dir}`);
      const outDir = (values['out-dir'] as string | undefined) ?? dir;
      const deps = await loadEngine();
      let failed = 0;
      let correct = 0;
      let scored = 0;
      const t0 = performance.now();
      for (const [i, job] of jobs.entries()) {
        const prefix = `[${i + 1}/${jobs.length}] ${job.name}:`;
        try {
          if (job.problem) throw new UsageError(job.problem);
          const out = join(outDir, `${job.name}.result.json`);
          refuseOverwritingInputs([['result', out]], [['spec', job.spec], ['image', job.image], ...(job.truth ? [['truth', job.truth] as [string, string]] : [])]);
          const r = runOne(deps, job.spec, job.image, opts, job.truth);
          writeResult(out, r.result);
          if (r.score) {
            correct += r.score.correct;
            scored += r.score.scored;
          }
          log(`${prefix} ${summaryLine(r.result, r.score)}`);
        } catch (e) {
          failed++;
          log(`${prefix} error: ${errorMessage(e)}`);
        }
      }
      const acc = scored ? `; ${correct}/${scored} cables correct` : '';
      log(`done: ${jobs.length - failed}/${jobs.length} images estimated in ${((performance.now() - t0) / 1000).toFixed(1)} s${acc}`);
      return failed ? 1 : 0;
    }
    if (!values.spec || !values.image || !values.out) throw new UsageError('--spec, --image and --out are required', true);
    const inputs: [string, string][] = [['--spec', values.spec as string], ['--image', values.image as string]];
    if (values.score) inputs.push(['--score', values.score as string]);
    const outputs: [string, string][] = [['--out', values.out as string]];
    if (values.overlay) outputs.push(['--overlay', values.overlay as string]);
    refuseOverwritingInputs(outputs, inputs);
    const deps = await loadEngine();
    const r = runOne(deps, values.spec as string, values.image as string, opts, values.score as string | undefined, values.overlay as string | undefined, via);
    writeResult(values.out as string, r.result);
    for (const c of r.result.cables) {
      const s = r.score?.cables.find((k) => k.id === c.id);
      const sc = s ? `  coverage ${(100 * s.coverage).toFixed(0)} %, precision ${(100 * s.precision).toFixed(0)} %${s.correct ? ', correct' : ''}` : '';
      const conf = c.confidence !== undefined ? ` ${c.confidence.toFixed(2)}` : '';
      log(`  ${c.id.padEnd(5)} ${(c.label ?? '').padEnd(8)} ${c.status.padEnd(9)}${conf} ${String(c.iterations)} it ${c.problems.join(',').padEnd(6)}${sc}${c.error ? `  (${c.error})` : ''}${c.shares_curve_with ? `  (${sharesCurveText(c.shares_curve_with)})` : ''}${(c.unsupported_share ?? 0) > 0.25 ? `  (curve ${(100 * c.unsupported_share!).toFixed(0)} % off its mask)` : ''}${c.free_tail_from_px ? `  (loop or U-turn: followed along its tangent from ${c.free_tail_from_px.map((v) => Math.round(v)).join(',')})` : ''}`);
    }
    for (const n of r.result.notices ?? []) log(`notice: ${n}`);
    log(`${values.out}: ${summaryLine(r.result, r.score)}${opts.pipeline === PAPER_PIPELINE ? " (the paper's method)" : ''}`);
    return 0;
  } catch (e) {
    logErr(`error: ${errorMessage(e)}`);
    if (e instanceof UsageError && e.withUsage) usage(rawLogErr);
    return e instanceof UsageError ? 2 : 1;
  }
}

runWhenScript(import.meta.url, main);
