// Component tests of the browser app's pure parts: the annotation state with undo/redo,
// the image ↔ screen transforms, colour picking and the CSV export.

import { describe, expect, it } from 'vitest';
import {
  AnnotationHistory,
  addCable,
  displayedStarts,
  withLiveCorners,
  EMPTY_ANNOTATION,
  flipExitSide,
  fromSpec,
  moveCable,
  moveCorner,
  overrideStart,
  placeCorner,
  removeCable,
  resetStart,
  setWidth,
  toSpec,
  updateCable,
  addFreeCable,
  setKind,
  setDiameterPx,
  setStartDirection,
  restoredAnnotation,
  addViaPoint,
} from '../web/src/app/annotation.ts';
import { resultCsv } from '../web/src/app/exports.ts';
import { fitToView, imageToScreen, MAX_SCALE, medianColor, pan, pixelUnder, screenToImage, zoomAt, type Viewport } from '../web/src/app/viewport.ts';
import type { FreeSpec, HarnessSpec, ResultFile, Vec2 } from '../web/src/contract/types.ts';
import { startPoints } from '../web/src/engine/preprocess.ts';

const annotated = () => {
  const h = new AnnotationHistory(EMPTY_ANNOTATION);
  h.apply(placeCorner([10, 100]));
  h.apply(placeCorner([10, 20]));
  h.apply(setWidth(8));
  h.apply(addCable([200, 0, 0]));
  h.apply(addCable([0, 200, 0]));
  h.apply(addCable([0, 0, 200]));
  return h;
};

describe('annotation state', () => {
  it('two clicks place the corners; a third starts a new pair', () => {
    const h = annotated();
    expect(h.state.first_corner).toEqual([10, 100]);
    expect(h.state.second_corner).toEqual([10, 20]);
    h.apply(placeCorner([5, 5]));
    expect(h.state.first_corner).toEqual([5, 5]);
    expect(h.state.second_corner).toBeNull();
  });

  it('undo and redo walk every edit back and forth; a new edit clears redo', () => {
    const h = annotated();
    const full = h.state;
    h.apply(updateCable('c2', { label: 'green', length_mm: 300 }));
    expect(h.state.cables[1]).toMatchObject({ label: 'green', length_mm: 300 });
    h.undo();
    expect(h.state).toEqual(full);
    h.redo();
    expect(h.state.cables[1]!.label).toBe('green');
    for (let i = 0; i < 7; i++) h.undo();
    expect(h.state).toEqual(EMPTY_ANNOTATION);
    expect(h.canUndo).toBe(false);
    h.redo();
    h.apply(setWidth(12));
    expect(h.canRedo).toBe(false);
  });

  it('edits that change nothing add no history entry', () => {
    const h = annotated();
    h.apply(setWidth(8));
    h.undo();
    expect(h.state.cables).toHaveLength(2); // the undo took back the third cable, not the no-op
  });

  it('reorders cables by drag indices, clamped', () => {
    const h = annotated();
    h.apply(moveCable(0, 2));
    expect(h.state.cables.map((c) => c.id)).toEqual(['c2', 'c3', 'c1']);
    h.apply(moveCable(2, -5));
    expect(h.state.cables.map((c) => c.id)).toEqual(['c1', 'c2', 'c3']);
    h.apply(moveCable(7, 0));
    expect(h.state.cables.map((c) => c.id)).toEqual(['c1', 'c2', 'c3']);
  });

  it('live mode draws the corners where the connector was found, and the starts with them; the annotation keeps its own', () => {
    const h = annotated();
    expect(withLiveCorners(h.state, null)).toBe(h.state);
    const drawn = withLiveCorners(h.state, [[15, 102], [15, 42]]);
    expect(displayedStarts(drawn).get('c2')).toEqual([15, 72]);
    expect(displayedStarts(h.state).get('c2')).toEqual([10, 60]);
    expect(h.state.first_corner).toEqual([10, 100]);
  });

  it("live mode draws free cables' starts where their ends were found, turning a direction the annotation gives; the annotation keeps its own", () => {
    const h = new AnnotationHistory();
    h.apply(setKind('free'));
    h.apply(addFreeCable([100, 40], [181, 49, 53]));
    h.apply(addFreeCable([300, 200], [48, 99, 157]));
    h.apply(setStartDirection('c1', [100, 140]));
    expect(withLiveCorners(h.state, null, null)).toBe(h.state);
    const drawn = withLiveCorners(h.state, [[0, 0], [0, 10]], { c1: { start_px: [104, 37], start_dir: [0.6, 0.8] }, c2: { start_px: [310, 190], start_dir: [1, 0] } });
    expect(drawn.cables.map((c) => [c.start_px, c.start_dir])).toEqual([
      [[104, 37], [0.6, 0.8]],
      // c2 has no direction in the annotation: the engine still finds it.
      [[310, 190], null],
    ]);
    expect(drawn.first_corner).toBe(h.state.first_corner);
    expect(h.state.cables.map((c) => c.start_px)).toEqual([[100, 40], [300, 200]]);
  });

  it('new cable ids never collide after removals', () => {
    const h = annotated();
    h.apply(removeCable('c1'));
    h.apply(addCable());
    expect(h.state.cables.map((c) => c.id)).toEqual(['c2', 'c3', 'c4']);
  });

  it('start points: computed at i/(n+1) of the connector, overridable, resettable', () => {
    const h = annotated();
    const starts = displayedStarts(h.state);
    expect(starts.get('c1')).toEqual([10, 80]);
    expect(starts.get('c2')).toEqual([10, 60]);
    expect(starts.get('c3')).toEqual([10, 40]);
    h.apply(overrideStart('c2', [30, 61]));
    expect(displayedStarts(h.state).get('c2')).toEqual([30, 61]);
    expect(toSpec(h.state).cables[1]!.start_px).toEqual([30, 61]);
    h.apply(resetStart('c2'));
    expect(toSpec(h.state).cables[1]!.start_px).toBeUndefined();
  });

  it('a drag previews many moves and records one undo step', () => {
    const h = annotated();
    const before = h.state;
    for (let x = 11; x < 30; x++) h.preview(moveCorner('first', [x, 100]));
    h.commitPreview();
    expect(h.state.first_corner).toEqual([29, 100]);
    h.undo();
    expect(h.state).toEqual(before);
  });

  it('the spec round-trips through the annotation and validates; exclusions and exit side survive', () => {
    const h = annotated();
    h.apply(updateCable('c3', { excluded: true }));
    h.apply(flipExitSide);
    const spec = toSpec(h.state) as HarnessSpec;
    expect(spec.exclude).toEqual(['c3']);
    expect(spec.exit_side).toBe('left');
    expect(toSpec(fromSpec(spec))).toEqual(spec);
    // The contract's start points for this spec are the displayed ones.
    expect(displayedStarts(h.state)).toEqual(startPoints(spec));
  });

  it('an incomplete annotation names what is missing', () => {
    const h = new AnnotationHistory();
    expect(() => toSpec(h.state)).toThrow(/connector corners.*at least one cable/);
    h.apply(placeCorner([1, 1]));
    h.apply(placeCorner([1, 50]));
    h.apply(addCable());
    h.apply(updateCable('c1', { excluded: true }));
    expect(() => toSpec(h.state)).toThrow(/at least one cable/);
  });

  it('free cables: a click adds a cable at its end, Shift-drag sets its direction, and the free-cable spec round-trips', () => {
    const h = new AnnotationHistory();
    h.apply(setKind('free'));
    expect(() => toSpec(h.state)).toThrow(/click the end of at least one cable/);
    h.apply(setDiameterPx(12));
    h.apply(addFreeCable([100.5, 40.5], [181, 49, 53]));
    h.apply(addFreeCable([300.5, 200.5], [48, 99, 157]));
    h.apply(setStartDirection('c1', [100.5, 140.5]));
    const spec = toSpec(h.state) as FreeSpec;
    expect('connector' in spec).toBe(false);
    expect(spec.cable_diameter_px).toBe(12);
    expect(spec.cables.map((c) => [c.id, c.start_px, c.start_dir ?? null])).toEqual([['c1', [100.5, 40.5], [0, 1]], ['c2', [300.5, 200.5], null]]);
    expect(displayedStarts(h.state)).toEqual(new Map([['c1', [100.5, 40.5]], ['c2', [300.5, 200.5]]]));
    expect(toSpec(fromSpec(spec))).toEqual(spec);
    // Via points are a harness's; a free cable takes none.
    expect(addViaPoint('c1', [5, 5])(h.state)).toBe(h.state);
    // Undo takes the direction back; a cable added without a start is named.
    h.undo();
    expect((toSpec(h.state) as FreeSpec).cables[0]!.start_dir).toBeUndefined();
    h.apply(addCable());
    expect(() => toSpec(h.state)).toThrow(/click where c3 starts/);
  });

  it('an annotation kept before free cables existed is restored as a harness', () => {
    const old = { ...EMPTY_ANNOTATION, cables: [] } as Record<string, unknown>;
    delete old.kind;
    delete old.cable_diameter_px;
    const a = restoredAnnotation(old as never);
    expect(a.kind).toBe('harness');
    expect(a.cable_diameter_px).toBeGreaterThan(0);
  });

  it('subscribers see every change', () => {
    const h = new AnnotationHistory();
    const seen: number[] = [];
    h.subscribe((a) => seen.push(a.cables.length));
    h.apply(addCable());
    h.apply(addCable());
    h.undo();
    expect(seen).toEqual([1, 2, 1]);
  });
});

describe('viewport geometry', () => {
  const views: Viewport[] = [
    { scale: 1, offsetX: 0, offsetY: 0 },
    { scale: 0.137, offsetX: 12.5, offsetY: -40 },
    { scale: 23.7, offsetX: -9000, offsetY: 311 },
  ];

  it('image ↔ screen are inverse at any zoom', () => {
    for (const v of views)
      for (const p of [[0, 0], [1399.5, 899.5], [-3, 7.25]] as Vec2[]) {
        const back = screenToImage(v, imageToScreen(v, p));
        expect(back[0]).toBeCloseTo(p[0], 9);
        expect(back[1]).toBeCloseTo(p[1], 9);
      }
  });

  it('zooming keeps the point under the cursor fixed, and is clamped', () => {
    for (const v of views) {
      const cursor: Vec2 = [321, 123];
      const under = screenToImage(v, cursor);
      const z = zoomAt(v, cursor, 1.7);
      expect(z.scale).toBeCloseTo(v.scale * 1.7);
      const after = screenToImage(z, cursor);
      expect(after[0]).toBeCloseTo(under[0], 9);
      expect(after[1]).toBeCloseTo(under[1], 9);
    }
    expect(zoomAt(views[2]!, [0, 0], 1000).scale).toBe(MAX_SCALE);
  });

  it('fit shows the whole image centred', () => {
    const v = fitToView(4000, 3000, 1000, 600, 0);
    expect(v.scale).toBeCloseTo(0.2);
    expect(imageToScreen(v, [0, 0])).toEqual([100, 0]);
    expect(imageToScreen(v, [4000, 3000])).toEqual([900, 600]);
  });

  it('pans by screen pixels whatever the zoom; the pixel under the cursor is the integer pixel or null outside', () => {
    const v = pan({ scale: 10, offsetX: 0, offsetY: 0 }, 5, -5);
    expect(pixelUnder(v, [5 + 10 * 3.99, -5 + 10 * 2.01], 10, 10)).toEqual([3, 2]);
    expect(pixelUnder(v, [0, 0], 10, 10)).toBeNull();
    expect(pixelUnder(v, [5 + 10 * 10, 0 + 5], 10, 10)).toBeNull();
  });

  it('a picked colour is the per-channel median of the patch, robust to an outlier', () => {
    const w = 5;
    const rgba = new Uint8Array(w * w * 4);
    for (let i = 0; i < w * w; i++) rgba.set([100 + (i % 3), 50, 20, 255], 4 * i);
    rgba.set([255, 255, 255, 255], 4 * 12); // a highlight in the middle
    expect(medianColor(rgba, w, w, 2, 2, 2)).toEqual([101, 50, 20]);
    // At the border the patch is cut, not wrapped.
    expect(medianColor(rgba, w, w, 0, 0, 1)).toEqual([100, 50, 20]);
  });
});

describe('CSV export', () => {
  it('has one row per point, mm from the first corner, quoted labels', () => {
    const spec = { version: 1, connector: { first_corner: [10, 20], second_corner: [10, 60], width_mm: 8 }, cable_diameter_mm: 1, cables: [] } as unknown as HarnessSpec;
    const result = {
      version: 1,
      image_size: [100, 100],
      mm_per_px: 0.2,
      elapsed_ms: 1,
      cables: [
        { id: 'c1', label: 'red, thick', status: 'ok', polyline: [[10, 20], [15, 25]], iterations: 1, problems: [] },
        { id: 'c2', status: 'failed', polyline: [], iterations: 6, problems: ['P1'] },
      ],
    } as ResultFile;
    expect(resultCsv(result, spec).trim().split('\n')).toEqual(['cable_id,label,status,index,x_px,y_px,x_mm,y_mm', 'c1,"red, thick",ok,0,10,20,0,0', 'c1,"red, thick",ok,1,15,25,1,1']);
  });
});
