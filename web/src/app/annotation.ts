// The annotation state: what the operator has said about the harness in the photo
// (connector corners, sizes, cables, start-point overrides) or, in free-cable mode, about
// loose cables (one end and a colour each), as plain data with pure edits, an undo/redo
// history, and the conversion to and from the contract's spec.

import { isFreeSpec, type AnySpec, type CableSpec, type FreeCableSpec, type HarnessSpec, type Rgb, type Vec2 } from '../contract/types.ts';
import { ContractError, validateFreeSpec, validateHarnessSpec } from '../contract/validate.ts';
import { insertViaPoint, mmPerPx, startPoints } from '../engine/preprocess.ts';

export interface CableDraft {
  id: string;
  label: string;
  color_rgb: Rgb;
  length_mm: number | null;
  /** The operator's dragged start point, original pixels; null = computed from the connector. */
  start_px: Vec2 | null;
  /** Kept from a loaded spec and written back unchanged. */
  offset_mm: number | null;
  excluded: boolean;
  /** Points the operator says the cable passes through (contract: via_px), in its order. */
  via_px: Vec2[];
  /** Free cables: the direction the cable leaves its start in (unit), null = found by the engine. */
  start_dir: Vec2 | null;
  /** Free cables: the start is where the cable enters the photo. */
  start_on_border: boolean;
}

/** A harness (connector and cables leaving it) or free cables (contract, "Free cables"). */
export type AnnotationKind = 'harness' | 'free';

export interface Annotation {
  first_corner: Vec2 | null;
  second_corner: Vec2 | null;
  width_mm: number;
  cable_diameter_mm: number;
  exit_side: 'right' | 'left';
  cables: CableDraft[];
  image: string | null;
  kind: AnnotationKind;
  /** Free cables: the smallest cable diameter D, px. */
  cable_diameter_px: number;
  /** Free cables: the photo's scale, when a loaded spec gave it (needed for lengths). */
  mm_per_px: number | null;
}

export const EMPTY_ANNOTATION: Annotation = {
  first_corner: null,
  second_corner: null,
  width_mm: 20,
  cable_diameter_mm: 1.5,
  exit_side: 'right',
  cables: [],
  image: null,
  kind: 'harness',
  cable_diameter_px: 10,
  mm_per_px: null,
};

export type Edit = (a: Annotation) => Annotation;

// ---- pure edits --------------------------------------------------------------------

/** A click on the photo while placing corners: the first click sets the first corner, the second the other. */
export const placeCorner =
  (p: Vec2): Edit =>
  (a) =>
    a.first_corner === null || (a.first_corner && a.second_corner)
      ? { ...a, first_corner: p, second_corner: a.first_corner && a.second_corner ? null : a.second_corner }
      : { ...a, second_corner: p };

export const moveCorner =
  (which: 'first' | 'second', p: Vec2): Edit =>
  (a) =>
    which === 'first' ? { ...a, first_corner: p } : { ...a, second_corner: p };

export const setWidth =
  (mm: number): Edit =>
  (a) => ({ ...a, width_mm: mm });

export const setDiameter =
  (mm: number): Edit =>
  (a) => ({ ...a, cable_diameter_mm: mm });

export const flipExitSide: Edit = (a) => ({ ...a, exit_side: a.exit_side === 'right' ? 'left' : 'right' });

/** A new cable at the end of the list, with the first free id `c<N>`. */
export const addCable =
  (color: Rgb = [128, 128, 128], label?: string): Edit =>
  (a) => {
    const ids = new Set(a.cables.map((c) => c.id));
    let n = a.cables.length + 1;
    while (ids.has(`c${n}`)) n++;
    const cable: CableDraft = { id: `c${n}`, label: label ?? `cable ${n}`, color_rgb: color, length_mm: null, start_px: null, offset_mm: null, excluded: false, via_px: [], start_dir: null, start_on_border: false };
    return { ...a, cables: [...a.cables, cable] };
  };

/** Free cables: a click on a cable's end adds it there, with the colour under the click. */
export const addFreeCable =
  (p: Vec2, color: Rgb): Edit =>
  (a) => {
    const added = addCable(color)(a);
    const c = added.cables[added.cables.length - 1]!;
    return updateCable(c.id, { start_px: p })(added);
  };

/** Switches between a harness and free cables; the cables stay (their starts become clicks to make). */
export const setKind =
  (kind: AnnotationKind): Edit =>
  (a) => (a.kind === kind ? a : { ...a, kind });

export const setDiameterPx =
  (px: number): Edit =>
  (a) => ({ ...a, cable_diameter_px: px });

/** Free cables: the direction a cable leaves its start in, towards `toward` (null: the engine finds it). */
export const setStartDirection =
  (id: string, toward: Vec2 | null): Edit =>
  (a) => {
    const c = a.cables.find((k) => k.id === id);
    if (!c?.start_px) return a;
    if (!toward) return updateCable(id, { start_dir: null })(a);
    const [dx, dy] = [toward[0] - c.start_px[0], toward[1] - c.start_px[1]];
    const n = Math.hypot(dx, dy);
    return n < 1 ? a : updateCable(id, { start_dir: [dx / n, dy / n] })(a);
  };

export const removeCable =
  (id: string): Edit =>
  (a) => ({ ...a, cables: a.cables.filter((c) => c.id !== id) });

/** Moves the cable at `from` to index `to` (drag to reorder); out-of-range indices are clamped. */
export const moveCable =
  (from: number, to: number): Edit =>
  (a) => {
    if (from < 0 || from >= a.cables.length) return a;
    const cables = [...a.cables];
    const [c] = cables.splice(from, 1);
    cables.splice(Math.max(0, Math.min(cables.length, to)), 0, c!);
    return { ...a, cables };
  };

export const updateCable =
  (id: string, patch: Partial<Omit<CableDraft, 'id'>>): Edit =>
  (a) => ({ ...a, cables: a.cables.map((c) => (c.id === id ? { ...c, ...patch } : c)) });

/** Drags a start point: an override wins over the computed i/(n+1) position (contract: start_px). */
export const overrideStart = (id: string, p: Vec2): Edit => updateCable(id, { start_px: p, offset_mm: null });

export const resetStart = (id: string): Edit => updateCable(id, { start_px: null, offset_mm: null });

/** A click on a wrong cable's path: the point joins its `via_px` where the cable passes it (by
 *  distance from the connector); a click within one diameter of one already there replaces it. */
export const addViaPoint =
  (id: string, p: Vec2): Edit =>
  (a) => {
    if (a.kind === 'free' || !a.first_corner || !a.second_corner) return a;
    const spec = toSpecLoose(a);
    const dPx = a.cable_diameter_mm / mmPerPx(spec);
    return updateCable(id, { via_px: insertViaPoint(spec, a.cables.find((c) => c.id === id)?.via_px ?? [], p, dPx) })(a);
  };

export const clearViaPoints = (id: string): Edit => updateCable(id, { via_px: [] });

// ---- spec conversion ---------------------------------------------------------------

/** What is still missing before the annotation is a spec the engine accepts, in the UI's words. */
export function missing(a: Annotation): string[] {
  const out: string[] = [];
  if (a.kind === 'free') {
    if (!(a.cable_diameter_px > 0)) out.push('enter the cable diameter (px, > 0)');
    const used = a.cables.filter((c) => !c.excluded);
    if (used.length === 0) out.push('click the end of at least one cable');
    const unplaced = used.filter((c) => !c.start_px).map((c) => c.id);
    if (unplaced.length) out.push(`click where ${unplaced.join(', ')} ${unplaced.length > 1 ? 'start' : 'starts'} (one end of each cable)`);
    return out;
  }
  if (!a.first_corner || !a.second_corner) out.push('click the two connector corners');
  if (!(a.width_mm > 0)) out.push('enter the connector width (mm, > 0)');
  if (!(a.cable_diameter_mm > 0)) out.push('enter the cable diameter (mm, > 0)');
  if (a.cables.filter((c) => !c.excluded).length === 0) out.push('add at least one cable');
  return out;
}

/** The contract's spec for this annotation (a harness spec, or a free-cable spec); throws
 *  ContractError naming the field. */
export function toSpec(a: Annotation): AnySpec {
  const gap = missing(a);
  if (gap.length) throw new ContractError('annotation', gap.join('; '));
  if (a.kind === 'free') return toFreeSpec(a);
  const cables: CableSpec[] = a.cables.map((c) => ({
    id: c.id,
    ...(c.label ? { label: c.label } : {}),
    color_rgb: c.color_rgb,
    ...(c.length_mm !== null ? { length_mm: c.length_mm } : {}),
    ...(c.start_px ? { start_px: c.start_px } : c.offset_mm !== null ? { offset_mm: c.offset_mm } : {}),
    ...(c.via_px.length ? { via_px: c.via_px } : {}),
  }));
  const excluded = a.cables.filter((c) => c.excluded).map((c) => c.id);
  const spec: HarnessSpec = {
    version: 1,
    ...(a.image ? { image: a.image } : {}),
    connector: { first_corner: a.first_corner!, second_corner: a.second_corner!, width_mm: a.width_mm },
    cable_diameter_mm: a.cable_diameter_mm,
    cables,
    ...(excluded.length ? { exclude: excluded } : {}),
    ...(a.exit_side === 'left' ? { exit_side: 'left' as const } : {}),
  };
  return validateHarnessSpec(spec);
}

function toFreeSpec(a: Annotation): AnySpec {
  const cables: FreeCableSpec[] = a.cables.map((c) => ({
    id: c.id,
    ...(c.label ? { label: c.label } : {}),
    color_rgb: c.color_rgb,
    start_px: c.start_px ?? [0, 0],
    ...(c.start_dir ? { start_dir: c.start_dir } : {}),
    ...(c.start_on_border ? { start_on_border: true } : {}),
    ...(c.length_mm !== null && a.mm_per_px ? { length_mm: c.length_mm } : {}),
  }));
  const excluded = a.cables.filter((c) => c.excluded).map((c) => c.id);
  return validateFreeSpec({
    version: 1,
    ...(a.image ? { image: a.image } : {}),
    cable_diameter_px: a.cable_diameter_px,
    ...(a.mm_per_px ? { mm_per_px: a.mm_per_px } : {}),
    cables,
    ...(excluded.length ? { exclude: excluded } : {}),
  });
}

/** An annotation kept by an earlier version of the app, with the fields added since filled in. */
export function restoredAnnotation(a: Annotation): Annotation {
  return {
    ...EMPTY_ANNOTATION,
    ...a,
    cables: a.cables.map((c) => ({ ...c, via_px: Array.isArray(c.via_px) ? c.via_px : [], start_dir: c.start_dir ?? null, start_on_border: c.start_on_border === true })),
  };
}

/** The annotation for a loaded spec (already validated), of either kind. */
export function fromSpec(spec: AnySpec): Annotation {
  const excluded = new Set(spec.exclude ?? []);
  // What both kinds say of a cable; each kind adds its own fields.
  const draft = (c: { id: string; label?: string; color_rgb: Rgb; length_mm?: number }, own: Pick<CableDraft, 'start_px' | 'offset_mm' | 'via_px' | 'start_dir' | 'start_on_border'>): CableDraft => ({
    id: c.id,
    label: c.label ?? '',
    color_rgb: c.color_rgb,
    length_mm: c.length_mm ?? null,
    excluded: excluded.has(c.id),
    ...own,
  });
  if (isFreeSpec(spec))
    return {
      ...EMPTY_ANNOTATION,
      kind: 'free',
      cable_diameter_px: spec.cable_diameter_px!,
      mm_per_px: spec.mm_per_px ?? null,
      image: spec.image ?? null,
      cables: spec.cables.map((c) => draft(c, { start_px: c.start_px, offset_mm: null, via_px: [], start_dir: c.start_dir ?? null, start_on_border: c.start_on_border === true })),
    };
  return {
    ...EMPTY_ANNOTATION,
    first_corner: spec.connector.first_corner,
    second_corner: spec.connector.second_corner,
    width_mm: spec.connector.width_mm,
    cable_diameter_mm: spec.cable_diameter_mm,
    exit_side: spec.exit_side ?? 'right',
    image: spec.image ?? null,
    cables: spec.cables.map((c) => draft(c, { start_px: c.start_px ?? null, offset_mm: c.offset_mm ?? null, via_px: c.via_px ?? [], start_dir: null, start_on_border: false })),
  };
}

/** Where live mode found free cables' starts (`start-track.ts`), by cable id. */
export type LiveStarts = Record<string, { start_px: Vec2; start_dir?: Vec2 }>;

/** The annotation with what live mode followed: the corners where the connector was found, or
 *  the starts where the free cables' ends were (and their directions, where the annotation
 *  gives one). Drawn so while live; the annotation itself takes them at Freeze. */
export function withLiveCorners(a: Annotation, corners: [Vec2, Vec2] | null, starts: LiveStarts | null = null): Annotation {
  if (a.kind === 'free') {
    if (!starts) return a;
    const moved = (c: CableDraft) => {
      const s = starts[c.id];
      return s ? { ...c, start_px: s.start_px, ...(c.start_dir && s.start_dir ? { start_dir: s.start_dir } : {}) } : c;
    };
    return { ...a, cables: a.cables.map(moved) };
  }
  return corners ? { ...a, first_corner: corners[0], second_corner: corners[1] } : a;
}

/** Where each cable starts (override or computed), or an empty map while corners are missing. */
export function displayedStarts(a: Annotation): Map<string, Vec2> {
  if (a.kind === 'free') return new Map(a.cables.filter((c) => c.start_px).map((c) => [c.id, c.start_px!]));
  if (!a.first_corner || !a.second_corner || !(a.width_mm > 0) || a.cables.length === 0) return new Map();
  try {
    return startPoints(toSpecLoose(a));
  } catch {
    return new Map();
  }
}

/** Like toSpec, but also for an annotation whose cables are all excluded (start points are still shown). */
function toSpecLoose(a: Annotation): HarnessSpec {
  return {
    version: 1,
    connector: { first_corner: a.first_corner!, second_corner: a.second_corner!, width_mm: a.width_mm },
    cable_diameter_mm: a.cable_diameter_mm > 0 ? a.cable_diameter_mm : 1,
    cables: a.cables.map((c) => ({ id: c.id, color_rgb: c.color_rgb, ...(c.start_px ? { start_px: c.start_px } : c.offset_mm !== null ? { offset_mm: c.offset_mm } : {}) })),
    ...(a.exit_side === 'left' ? { exit_side: 'left' as const } : {}),
  };
}

// ---- history -----------------------------------------------------------------------

/** Undo/redo over annotations. A drag previews edits and commits one history entry at the end. */
export class AnnotationHistory {
  private past: Annotation[] = [];
  private future: Annotation[] = [];
  private previewBase: Annotation | null = null;
  private listeners = new Set<(a: Annotation) => void>();

  constructor(
    private current: Annotation = EMPTY_ANNOTATION,
    private readonly limit = 200,
  ) {}

  get state(): Annotation {
    return this.current;
  }
  get canUndo(): boolean {
    return this.past.length > 0;
  }
  get canRedo(): boolean {
    return this.future.length > 0;
  }

  subscribe(fn: (a: Annotation) => void): () => void {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  /** One undoable edit. Edits that change nothing leave the history alone. */
  apply(edit: Edit): void {
    this.commitPreview();
    const next = edit(this.current);
    if (next === this.current || sameAnnotation(next, this.current)) return;
    this.past.push(this.current);
    if (this.past.length > this.limit) this.past.shift();
    this.future = [];
    this.set(next);
  }

  /** A transient edit during a drag: shown at once, recorded only by `commitPreview`. */
  preview(edit: Edit): void {
    this.previewBase ??= this.current;
    this.set(edit(this.current));
  }

  commitPreview(): void {
    if (!this.previewBase) return;
    const base = this.previewBase;
    this.previewBase = null;
    if (sameAnnotation(base, this.current)) return;
    this.past.push(base);
    this.future = [];
  }

  undo(): void {
    this.commitPreview();
    const prev = this.past.pop();
    if (!prev) return;
    this.future.push(this.current);
    this.set(prev);
  }

  redo(): void {
    this.commitPreview();
    const next = this.future.pop();
    if (!next) return;
    this.past.push(this.current);
    this.set(next);
  }

  /** Starts over from `a` with an empty history (a restored session). */
  reset(a: Annotation): void {
    this.past = [];
    this.future = [];
    this.previewBase = null;
    this.set(a);
  }

  /** Replaces the whole annotation (a loaded spec) as one undoable step. */
  replace(a: Annotation): void {
    this.apply(() => a);
  }

  private set(a: Annotation): void {
    this.current = a;
    for (const l of this.listeners) l(a);
  }
}

function sameAnnotation(a: Annotation, b: Annotation): boolean {
  return JSON.stringify(a) === JSON.stringify(b);
}
