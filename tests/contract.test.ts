import { describe, expect, it } from 'vitest';
import { scoreResult } from '../web/src/contract/scoring.ts';
import type { ResultFile, TruthFile, Vec2 } from '../web/src/contract/types.ts';
import { checkSpecAgainstImage, ContractError, parseJson, validateHarnessSpec, validateResult, validateTruth } from '../web/src/contract/validate.ts';

const good = () => ({
  version: 1,
  image: 'a.jpeg',
  connector: { first_corner: [185, 500], second_corner: [185, 270], width_mm: 27 },
  cable_diameter_mm: 1.32,
  cables: [
    { id: 'c1', label: 'black', color_rgb: [71, 54, 57], length_mm: 550 },
    { id: 'c2', label: 'red', color_rgb: [181, 49, 53], start_px: [190, 478] },
  ],
  exclude: ['c2'],
  extra_field: { kept: true },
});

function failure(mutate: (s: ReturnType<typeof good> & Record<string, unknown>) => void): ContractError {
  const s = good() as ReturnType<typeof good> & Record<string, unknown>;
  mutate(s);
  try {
    validateHarnessSpec(s);
  } catch (e) {
    expect(e).toBeInstanceOf(ContractError);
    return e as ContractError;
  }
  throw new Error('spec was accepted');
}

describe('harness spec validation', () => {
  it('accepts the contract example and keeps unknown fields', () => {
    const s = validateHarnessSpec(good()) as unknown as Record<string, unknown>;
    expect(s.extra_field).toEqual({ kept: true });
  });

  it.each([
    ['version', (s: Record<string, unknown>) => (s.version = 2), /version: must be 1/],
    ['zero connector width', (s: any) => (s.connector.width_mm = 0), /connector\.width_mm: must be greater than 0/],
    ['same corners', (s: any) => (s.connector.second_corner = [185, 500]), /same point/],
    ['no cables', (s: any) => (s.cables = []), /cables: must list at least one cable/],
    ['colour out of range', (s: any) => (s.cables[1].color_rgb = [181, 300, 53]), /cables\[1\]\.color_rgb\[1\]: must be an integer 0–255, got 300/],
    ['colour not a triple', (s: any) => (s.cables[0].color_rgb = [1, 2]), /cables\[0\]\.color_rgb: must be \[r, g, b\]/],
    ['duplicate id', (s: any) => (s.cables[1].id = 'c1'), /"c1" is used twice/],
    ['unknown exclude', (s: any) => (s.exclude = ['c9']), /exclude\[0\]: "c9" is not a cable id/],
    ['negative length', (s: any) => (s.cables[0].length_mm = -5), /cables\[0\]\.length_mm: must be greater than 0/],
    ['bad exit side', (s: any) => (s.exit_side = 'up'), /exit_side: must be "left" or "right"/],
    ['diameter', (s: any) => (s.cable_diameter_mm = 'thin'), /cable_diameter_mm: must be a finite number/],
    ['start point', (s: any) => (s.cables[1].start_px = [1]), /cables\[1\]\.start_px: must be \[x, y\]/],
    ['via points not a list', (s: any) => (s.cables[1].via_px = [3, 4]), /cables\[1\]\.via_px\[0\]: must be \[x, y\], got 3/],
    ['a via point not finite', (s: any) => (s.cables[0].via_px = [[1, 2], [3, 'x']]), /cables\[0\]\.via_px\[1\]\[1\]: must be a finite number/],
    ['too many via points', (s: any) => (s.cables[0].via_px = Array.from({ length: 65 }, (_, i) => [i, i])), /cables\[0\]\.via_px: lists 65 points, more than the 64/],
    ['no connector', (s: any) => delete s.connector, /connector: missing: a harness spec gives its connector corners \(a spec without a connector is a free-cable spec/],
  ])('names the field: %s', (_name, mutate, message) => {
    expect(failure(mutate as never).message).toMatch(message);
  });

  it('rejects clicks outside the photo', () => {
    const s = validateHarnessSpec(good());
    expect(() => checkSpecAgainstImage(s, 180, 600)).toThrow(/connector\.first_corner: \(185, 500\) is outside the 180×600 photo/);
    expect(() => checkSpecAgainstImage(s, 1000, 480)).toThrow(/connector\.first_corner/);
    expect(() => checkSpecAgainstImage(s, 1000, 1000)).not.toThrow();
  });

  it('reports malformed JSON with the file name', () => {
    expect(() => parseJson('{"version": 1,', 'x.harness.json')).toThrow(/x\.harness\.json: is not valid JSON/);
  });
});

describe('result and truth validation', () => {
  const result: ResultFile = {
    version: 1,
    image_size: [100, 100],
    mm_per_px: 0.1,
    cables: [{ id: 'c1', status: 'ok', polyline: [[1, 2], [3, 4]], iterations: 1, problems: [] }],
    elapsed_ms: 3,
  };
  it('accepts a contract result and refuses a failed cable with a polyline', () => {
    expect(validateResult(result)).toBeTruthy();
    const bad = structuredClone(result);
    bad.cables[0]!.status = 'failed';
    expect(() => validateResult(bad)).toThrow(/must be empty when the status is failed/);
  });
  it('checks the shared-stretch flag it adds and names the faulty entry', () => {
    const flagged = structuredClone(result);
    flagged.cables[0]!.shares_curve_with = [{ id: 'c2', length_d: 13.6 }];
    expect(validateResult(flagged)).toBeTruthy();
    const noLength = structuredClone(flagged) as unknown as { cables: { shares_curve_with: unknown[] }[] };
    noLength.cables[0]!.shares_curve_with = [{ id: 'c2' }];
    expect(() => validateResult(noLength)).toThrow(/cables\[0\]\.shares_curve_with\[0\]\.length_d/);
    noLength.cables[0]!.shares_curve_with = 'c2' as unknown as unknown[];
    expect(() => validateResult(noLength)).toThrow(/shares_curve_with: must be a list/);
  });
  it.each(['start_hidden', 'occluded'])('takes the live flag %s only as true and never on an ok cable', (flag) => {
    const flagged = structuredClone(result) as unknown as { cables: ({ status: string } & Record<string, unknown>)[] };
    flagged.cables[0]!.status = 'uncertain';
    flagged.cables[0]![flag] = true;
    expect(validateResult(flagged)).toBeTruthy();
    flagged.cables[0]!.status = 'ok';
    expect(() => validateResult(flagged)).toThrow(new RegExp(`cables\\[0\\]\\.status: cannot be ok when ${flag} is true`));
    flagged.cables[0]![flag] = 'yes';
    expect(() => validateResult(flagged)).toThrow(new RegExp(`cables\\[0\\]\\.${flag}: must be true when present, got`));
  });
  it('takes a confidence in [0, 1] and names one outside it', () => {
    const sure = structuredClone(result);
    sure.cables[0]!.confidence = 0.97;
    expect(validateResult(sure)).toBeTruthy();
    sure.cables[0]!.confidence = 1.2;
    expect(() => validateResult(sure)).toThrow(/cables\[0\]\.confidence: must be at most 1, got 1.2/);
  });
  it('reads skip flags from truth', () => {
    const t = validateTruth({ version: 1, cables: [{ id: 'a', polyline: [[0, 0]], skip: true }] });
    expect(t.cables[0]!.skip).toBe(true);
  });
});

describe('scoring', () => {
  const line = (y: number, x0 = 0, x1 = 400): Vec2[] => Array.from({ length: 41 }, (_, i) => [x0 + ((x1 - x0) * i) / 40, y] as Vec2);
  const truth: TruthFile = { version: 1, cables: [{ id: 'a', polyline: line(100) }, { id: 'b', polyline: line(200) }, { id: 'c', polyline: line(300), skip: true }] };
  const res = (cables: { id: string; polyline: Vec2[] }[]): ResultFile => ({
    version: 1,
    image_size: [500, 500],
    mm_per_px: 0.1,
    elapsed_ms: 1,
    cables: cables.map((c) => ({ ...c, status: 'ok' as const, iterations: 1, problems: [] })),
  });

  it('an exact estimate is correct, a skipped cable is not scored', () => {
    const s = scoreResult(res([{ id: 'a', polyline: line(100) }, { id: 'b', polyline: line(200) }]), truth, 10);
    expect(s.scored).toBe(2);
    expect(s.accuracy).toBe(1);
    expect(s.mean_error_d).toBeCloseTo(0, 6);
  });

  it('an estimate off by more than one diameter is wrong; within it is right', () => {
    const s = scoreResult(res([{ id: 'a', polyline: line(109) }, { id: 'b', polyline: line(212) }]), truth, 10);
    expect(s.cables.map((c) => c.correct)).toEqual([true, false]);
    expect(s.cables[0]!.errors_d[0]).toBeCloseTo(0.9, 6);
  });

  it('an estimate that stops half way has half the coverage and full precision', () => {
    const s = scoreResult(res([{ id: 'a', polyline: line(100, 0, 200) }]), truth, 10);
    expect(s.cables[0]!.coverage).toBeCloseTo(0.5, 1);
    expect(s.cables[0]!.precision).toBeCloseTo(1, 6);
    expect(s.cables[0]!.correct).toBe(false);
    expect(s.cables[1]!.status).toBe('missing');
  });

  it('an estimate that overshoots loses precision', () => {
    const s = scoreResult(res([{ id: 'a', polyline: [...line(100), [400, 200]] }]), truth, 10);
    expect(s.cables[0]!.coverage).toBe(1);
    expect(s.cables[0]!.precision).toBeLessThan(0.9);
  });
});
