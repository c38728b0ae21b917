// Validation of contract files: every failure names the field and why, so a person
// can fix the file. Unknown extra fields are kept (the contract may grow).

import type { AnySpec, CableSpec, FreeCableSpec, FreeSpec, HarnessSpec, ResultFile, TruthFile, Vec2 } from './types.ts';

export class ContractError extends Error {
  constructor(
    readonly field: string,
    readonly reason: string,
  ) {
    super(`${field}: ${reason}`);
    this.name = 'ContractError';
  }
}

type Obj = Record<string, unknown>;

/** More via points than this is not a correction but a tracing (and a way to make one request
 *  arbitrarily slow): each point costs two propagations. */
export const MAX_VIA_POINTS = 64;

function isObj(x: unknown): x is Obj {
  return typeof x === 'object' && x !== null && !Array.isArray(x);
}

function describe(x: unknown): string {
  if (x === undefined) return 'missing';
  if (x === null) return 'null';
  if (Array.isArray(x)) return `an array of ${x.length}`;
  if (typeof x === 'string') return `"${x.length > 40 ? x.slice(0, 40) + '…' : x}"`;
  return typeof x === 'object' ? 'an object' : String(x);
}

function num(x: unknown, field: string, opts: { min?: number; max?: number; positive?: boolean } = {}): number {
  if (typeof x !== 'number' || !Number.isFinite(x)) throw new ContractError(field, `must be a finite number, got ${describe(x)}`);
  if (opts.positive && !(x > 0)) throw new ContractError(field, `must be greater than 0, got ${x}`);
  if (opts.min !== undefined && x < opts.min) throw new ContractError(field, `must be at least ${opts.min}, got ${x}`);
  if (opts.max !== undefined && x > opts.max) throw new ContractError(field, `must be at most ${opts.max}, got ${x}`);
  return x;
}

function vec2(x: unknown, field: string): Vec2 {
  if (!Array.isArray(x) || x.length !== 2) throw new ContractError(field, `must be [x, y], got ${describe(x)}`);
  return [num(x[0], `${field}[0]`), num(x[1], `${field}[1]`)];
}

function str(x: unknown, field: string): string {
  if (typeof x !== 'string' || x.length === 0) throw new ContractError(field, `must be a non-empty string, got ${describe(x)}`);
  return x;
}

function version(x: unknown, field = 'version'): 1 {
  if (x !== 1) throw new ContractError(field, `must be 1, got ${describe(x)}`);
  return 1;
}

function cable(x: unknown, i: number): CableSpec {
  const f = `cables[${i}]`;
  if (!isObj(x)) throw new ContractError(f, `must be an object, got ${describe(x)}`);
  const id = str(x.id, `${f}.id`);
  const out: CableSpec = { ...x, id, color_rgb: rgb(x.color_rgb, `${f}.color_rgb`) };
  if (x.label !== undefined && typeof x.label !== 'string') throw new ContractError(`${f}.label`, `must be a string, got ${describe(x.label)}`);
  if (x.length_mm !== undefined) out.length_mm = num(x.length_mm, `${f}.length_mm`, { positive: true });
  if (x.start_px !== undefined) out.start_px = vec2(x.start_px, `${f}.start_px`);
  if (x.offset_mm !== undefined) out.offset_mm = num(x.offset_mm, `${f}.offset_mm`, { min: 0 });
  if (x.via_px !== undefined) {
    if (!Array.isArray(x.via_px)) throw new ContractError(`${f}.via_px`, `must be a list of [x, y], got ${describe(x.via_px)}`);
    if (x.via_px.length > MAX_VIA_POINTS) throw new ContractError(`${f}.via_px`, `lists ${x.via_px.length} points, more than the ${MAX_VIA_POINTS} a cable may have`);
    out.via_px = x.via_px.map((p, k) => vec2(p, `${f}.via_px[${k}]`));
  }
  return out;
}

/** Checks a parsed `*.harness.json`; throws ContractError naming the first bad field. */
export function validateHarnessSpec(x: unknown): HarnessSpec {
  if (!isObj(x)) throw new ContractError('spec', `must be a JSON object, got ${describe(x)}`);
  version(x.version);
  const con = x.connector;
  if (con === undefined)
    throw new ContractError('connector', 'missing: a harness spec gives its connector corners (a spec without a connector is a free-cable spec: give every cable a start_px and cable_diameter_px)');
  if (!isObj(con)) throw new ContractError('connector', `must be an object, got ${describe(con)}`);
  const first = vec2(con.first_corner, 'connector.first_corner');
  const second = vec2(con.second_corner, 'connector.second_corner');
  if (Math.hypot(first[0] - second[0], first[1] - second[1]) < 2)
    throw new ContractError('connector', 'first_corner and second_corner are the same point; click both ends of the connector edge');
  const width = num(con.width_mm, 'connector.width_mm', { positive: true });
  const d = num(x.cable_diameter_mm, 'cable_diameter_mm', { positive: true });
  if (d > width) throw new ContractError('cable_diameter_mm', `${d} mm is wider than the connector (${width} mm)`);
  if (!Array.isArray(x.cables) || x.cables.length === 0) throw new ContractError('cables', 'must list at least one cable');
  const cables = x.cables.map(cable);
  // Side by side at the connector edge, n cables take n·D of its width (Section 3.1's geometry).
  if (cables.length * d > width * (1 + 1e-9))
    throw new ContractError('cables', `${cables.length} cables of ${d} mm need ${+(cables.length * d).toFixed(3)} mm side by side, more than the connector's ${width} mm (check cable_diameter_mm and connector.width_mm)`);
  const seen = new Set<string>();
  cables.forEach((c, i) => {
    if (seen.has(c.id)) throw new ContractError(`cables[${i}].id`, `"${c.id}" is used twice`);
    seen.add(c.id);
    if (c.offset_mm !== undefined && c.offset_mm > width)
      throw new ContractError(`cables[${i}].offset_mm`, `${c.offset_mm} mm is beyond the connector width (${width} mm)`);
  });
  let exclude: string[] | undefined;
  if (x.exclude !== undefined) {
    if (!Array.isArray(x.exclude)) throw new ContractError('exclude', `must be a list of cable ids, got ${describe(x.exclude)}`);
    exclude = x.exclude.map((e, i) => {
      const id = str(e, `exclude[${i}]`);
      if (!seen.has(id)) throw new ContractError(`exclude[${i}]`, `"${id}" is not a cable id`);
      return id;
    });
  }
  if (x.exit_side !== undefined && x.exit_side !== 'left' && x.exit_side !== 'right')
    throw new ContractError('exit_side', `must be "left" or "right", got ${describe(x.exit_side)}`);
  if (x.image !== undefined && typeof x.image !== 'string') throw new ContractError('image', `must be a file name, got ${describe(x.image)}`);
  const out: HarnessSpec = { ...x, version: 1, connector: { ...con, first_corner: first, second_corner: second, width_mm: width }, cable_diameter_mm: d, cables } as HarnessSpec;
  if (exclude) out.exclude = exclude;
  return out;
}

/** The largest cable diameter a free-cable spec may give, px: a working frame at the lowest
 *  px/D keeps a cable of this width in a few hundred pixels' photo. */
export const MAX_DIAMETER_PX = 500;

/** Colour as [r, g, b] integers 0–255 (`field` names it). */
function rgb(c: unknown, field: string): [number, number, number] {
  if (!Array.isArray(c) || c.length !== 3) throw new ContractError(field, `must be [r, g, b], got ${describe(c)}`);
  c.forEach((v, k) => {
    if (typeof v !== 'number' || !Number.isInteger(v) || v < 0 || v > 255)
      throw new ContractError(`${field}[${k}]`, `must be an integer 0–255, got ${describe(v)}`);
  });
  return [c[0], c[1], c[2]];
}

function freeCable(x: unknown, i: number): FreeCableSpec {
  const f = `cables[${i}]`;
  if (!isObj(x)) throw new ContractError(f, `must be an object, got ${describe(x)}`);
  const id = str(x.id, `${f}.id`);
  const out: FreeCableSpec = { ...x, id, color_rgb: rgb(x.color_rgb, `${f}.color_rgb`), start_px: [0, 0] };
  if (x.start_px === undefined) throw new ContractError(`${f}.start_px`, 'missing: a free cable is given by a point on one of its ends');
  out.start_px = vec2(x.start_px, `${f}.start_px`);
  if (x.label !== undefined && typeof x.label !== 'string') throw new ContractError(`${f}.label`, `must be a string, got ${describe(x.label)}`);
  if (x.start_dir !== undefined) {
    const u = vec2(x.start_dir, `${f}.start_dir`);
    const n = Math.hypot(u[0], u[1]);
    if (Math.abs(n - 1) > 0.01) throw new ContractError(`${f}.start_dir`, `must be a unit vector (length 1), got length ${+n.toPrecision(3)}`);
    out.start_dir = [u[0] / n, u[1] / n];
  }
  if (x.start_on_border !== undefined && typeof x.start_on_border !== 'boolean')
    throw new ContractError(`${f}.start_on_border`, `must be true or false, got ${describe(x.start_on_border)}`);
  if (x.diameter_px !== undefined) out.diameter_px = num(x.diameter_px, `${f}.diameter_px`, { positive: true, max: MAX_DIAMETER_PX });
  if (x.length_mm !== undefined) out.length_mm = num(x.length_mm, `${f}.length_mm`, { positive: true });
  for (const field of ['connector', 'offset_mm', 'via_px'] as const)
    if (x[field] !== undefined) throw new ContractError(`${f}.${field}`, 'is a harness field; a free cable is given by start_px (and start_dir)');
  return out;
}

/** Checks a parsed free-cable spec (contract, "Free cables"); throws ContractError naming
 *  the first bad field. */
export function validateFreeSpec(x: unknown): FreeSpec {
  if (!isObj(x)) throw new ContractError('spec', `must be a JSON object, got ${describe(x)}`);
  version(x.version);
  if (x.connector !== undefined) throw new ContractError('connector', 'a free-cable spec has no connector (this is a harness spec)');
  const out: FreeSpec = { ...x, version: 1, cables: [] } as FreeSpec;
  if (x.cable_diameter_px !== undefined) out.cable_diameter_px = num(x.cable_diameter_px, 'cable_diameter_px', { positive: true, max: MAX_DIAMETER_PX });
  if (x.mm_per_px !== undefined) out.mm_per_px = num(x.mm_per_px, 'mm_per_px', { positive: true });
  if (x.cable_diameter_mm !== undefined) out.cable_diameter_mm = num(x.cable_diameter_mm, 'cable_diameter_mm', { positive: true });
  if (out.cable_diameter_px === undefined) {
    if (out.cable_diameter_mm === undefined) throw new ContractError('cable_diameter_px', 'missing: give the smallest cable diameter in pixels (or cable_diameter_mm with mm_per_px)');
    if (out.mm_per_px === undefined) throw new ContractError('mm_per_px', `missing: cable_diameter_mm (${out.cable_diameter_mm} mm) needs mm_per_px to become pixels`);
    out.cable_diameter_px = out.cable_diameter_mm / out.mm_per_px;
    if (out.cable_diameter_px > MAX_DIAMETER_PX)
      throw new ContractError('cable_diameter_mm', `${out.cable_diameter_mm} mm at ${out.mm_per_px} mm/px is ${out.cable_diameter_px.toFixed(0)} px, more than ${MAX_DIAMETER_PX} px`);
  }
  if (!Array.isArray(x.cables) || x.cables.length === 0) throw new ContractError('cables', 'must list at least one cable');
  out.cables = x.cables.map(freeCable);
  const seen = new Set<string>();
  out.cables.forEach((c, i) => {
    if (seen.has(c.id)) throw new ContractError(`cables[${i}].id`, `"${c.id}" is used twice`);
    seen.add(c.id);
    if (c.length_mm !== undefined && out.mm_per_px === undefined)
      throw new ContractError(`cables[${i}].length_mm`, 'needs mm_per_px to become pixels (or leave length_mm out: the cable is followed to its end)');
    if (c.diameter_px !== undefined && c.diameter_px < out.cable_diameter_px! * (1 - 1e-9))
      throw new ContractError(`cables[${i}].diameter_px`, `${c.diameter_px} px is under cable_diameter_px (${out.cable_diameter_px} px), which is the smallest diameter`);
  });
  if (x.exclude !== undefined) {
    if (!Array.isArray(x.exclude)) throw new ContractError('exclude', `must be a list of cable ids, got ${describe(x.exclude)}`);
    out.exclude = x.exclude.map((e, i) => {
      const id = str(e, `exclude[${i}]`);
      if (!seen.has(id)) throw new ContractError(`exclude[${i}]`, `"${id}" is not a cable id`);
      return id;
    });
  }
  if (x.image !== undefined && typeof x.image !== 'string') throw new ContractError('image', `must be a file name, got ${describe(x.image)}`);
  return out;
}

/** Checks either kind of spec: one without a connector is a free-cable spec. */
export function validateSpec(x: unknown): AnySpec {
  return isObj(x) && x.connector === undefined ? validateFreeSpec(x) : validateHarnessSpec(x);
}

/** A free-cable spec's image-dependent checks: the starts on the photo. */
export function checkFreeSpecAgainstImage(spec: FreeSpec, width: number, height: number): void {
  spec.cables.forEach((c, i) => {
    const p = c.start_px;
    if (!(p[0] >= 0 && p[1] >= 0 && p[0] <= width - 1 && p[1] <= height - 1))
      throw new ContractError(`cables[${i}].start_px`, `(${p[0]}, ${p[1]}) is outside the ${width}×${height} photo`);
  });
}

/** Image-dependent checks: the clicks must lie on the photo. */
export function checkSpecAgainstImage(spec: HarnessSpec, width: number, height: number): void {
  const inside = (p: Vec2) => p[0] >= 0 && p[1] >= 0 && p[0] <= width - 1 && p[1] <= height - 1;
  const where = (p: Vec2) => `(${p[0]}, ${p[1]}) is outside the ${width}×${height} photo`;
  if (!inside(spec.connector.first_corner)) throw new ContractError('connector.first_corner', where(spec.connector.first_corner));
  if (!inside(spec.connector.second_corner)) throw new ContractError('connector.second_corner', where(spec.connector.second_corner));
  spec.cables.forEach((c, i) => {
    if (c.start_px && !inside(c.start_px)) throw new ContractError(`cables[${i}].start_px`, where(c.start_px));
    c.via_px?.forEach((p, k) => {
      if (!inside(p)) throw new ContractError(`cables[${i}].via_px[${k}]`, where(p));
    });
  });
}

function polyline(x: unknown, field: string): Vec2[] {
  if (!Array.isArray(x)) throw new ContractError(field, `must be a list of [x, y], got ${describe(x)}`);
  return x.map((p, i) => vec2(p, `${field}[${i}]`));
}

export function validateTruth(x: unknown): TruthFile {
  if (!isObj(x)) throw new ContractError('truth', `must be a JSON object, got ${describe(x)}`);
  version(x.version);
  if (!Array.isArray(x.cables)) throw new ContractError('cables', 'must be a list');
  const cables = x.cables.map((c, i) => {
    if (!isObj(c)) throw new ContractError(`cables[${i}]`, 'must be an object');
    return { ...c, id: str(c.id, `cables[${i}].id`), polyline: polyline(c.polyline, `cables[${i}].polyline`), skip: c.skip === true };
  });
  return { ...x, version: 1, cables } as TruthFile;
}

export function validateResult(x: unknown): ResultFile {
  if (!isObj(x)) throw new ContractError('result', `must be a JSON object, got ${describe(x)}`);
  version(x.version);
  vec2(x.image_size, 'image_size');
  num(x.mm_per_px, 'mm_per_px', { positive: true });
  num(x.elapsed_ms, 'elapsed_ms', { min: 0 });
  if (!Array.isArray(x.cables)) throw new ContractError('cables', 'must be a list');
  x.cables.forEach((c, i) => {
    if (!isObj(c)) throw new ContractError(`cables[${i}]`, 'must be an object');
    str(c.id, `cables[${i}].id`);
    if (c.confidence !== undefined) num(c.confidence, `cables[${i}].confidence`, { min: 0, max: 1 });
    if (c.status !== 'ok' && c.status !== 'uncertain' && c.status !== 'failed')
      throw new ContractError(`cables[${i}].status`, `must be ok, uncertain or failed, got ${describe(c.status)}`);
    const pl = polyline(c.polyline, `cables[${i}].polyline`);
    if (c.status === 'failed' && pl.length > 0) throw new ContractError(`cables[${i}].polyline`, 'must be empty when the status is failed');
    num(c.iterations, `cables[${i}].iterations`, { min: 0 });
    if (!Array.isArray(c.problems)) throw new ContractError(`cables[${i}].problems`, 'must be a list');
    if (c.algorithm !== undefined && c.algorithm !== 'fwp' && c.algorithm !== 'bwp')
      throw new ContractError(`cables[${i}].algorithm`, `must be fwp or bwp when present, got ${describe(c.algorithm)}`);
    if (c.start_hidden !== undefined && c.start_hidden !== true) throw new ContractError(`cables[${i}].start_hidden`, `must be true when present, got ${describe(c.start_hidden)}`);
    if (c.start_hidden === true && c.status === 'ok') throw new ContractError(`cables[${i}].status`, 'cannot be ok when start_hidden is true');
    if (c.occluded !== undefined && c.occluded !== true) throw new ContractError(`cables[${i}].occluded`, `must be true when present, got ${describe(c.occluded)}`);
    if (c.occluded === true && c.status === 'ok') throw new ContractError(`cables[${i}].status`, 'cannot be ok when occluded is true');
    if (c.shares_curve_with !== undefined) {
      if (!Array.isArray(c.shares_curve_with)) throw new ContractError(`cables[${i}].shares_curve_with`, 'must be a list when present');
      c.shares_curve_with.forEach((s, k) => {
        const at = `cables[${i}].shares_curve_with[${k}]`;
        if (!isObj(s)) throw new ContractError(at, 'must be an object');
        str(s.id, `${at}.id`);
        num(s.length_d, `${at}.length_d`, { positive: true });
      });
    }
  });
  return x as unknown as ResultFile;
}

/** Parses JSON text, naming the file in the error. */
export function parseJson(text: string, what: string): unknown {
  try {
    // A byte-order mark is how some editors start UTF-8 files; it is not part of the JSON.
    return JSON.parse(text.charCodeAt(0) === 0xfeff ? text.slice(1) : text);
  } catch (e) {
    throw new ContractError(what, `is not valid JSON (${(e as Error).message})`);
  }
}
