// The cable table: one row per cable of the annotation (label, colour, length, skip, status)
// and the selected cable's details (status, problems, the critique's history). Rows are
// built through the DOM API; what a row changes goes back through its callbacks.

import type { CableResult, Rgb } from '../../contract/types.ts';
import { sharesCurveText } from '../../engine/driver.ts';
import type { CableDraft } from '../annotation.ts';
import { dropZone, el } from '../dom.ts';

/** Why a live frame's cable is `start_hidden` (`connector-track.ts`, step 4). */
const START_HIDDEN_TEXT = "this frame does not show the cable's start as the annotated frame did (covered by a hand?): its curve was guessed from there, so it is not reported ok";

/** Why a live frame's cable is `occluded` (`occluders.ts`). */
const OCCLUDED_TEXT = 'its curve runs under something the annotated frame did not have on the bench (a hand?): what lies under it was not seen, so it is not reported ok';

export const hex = (c: Rgb) => '#' + c.map((v) => v.toString(16).padStart(2, '0')).join('');

export const fromHex = (s: string): Rgb | null => {
  const m = /^#?([0-9a-f]{6})$/i.exec(s.trim());
  if (!m) return null;
  const n = parseInt(m[1]!, 16);
  return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
};

export interface RowContext {
  result: CableResult | undefined;
  selected: boolean;
  /** The swatch is waiting for a click on the photo. */
  picking: boolean;
  select(): void;
  edit(change: Partial<Pick<CableDraft, 'label' | 'color_rgb' | 'length_mm' | 'excluded'>>): void;
  remove(): void;
  /** Moves the cable at index `from` to this row's place. */
  move(from: number): void;
  pick(): void;
  refuse(message: string): void;
}

/** The row of cable `c` (at `index` in the table). */
export function cableRow(c: CableDraft, index: number, ctx: RowContext): HTMLTableRowElement {
  const tr = el('tr', { 'data-testid': 'cable-row', 'data-id': c.id });
  if (ctx.selected) tr.classList.add('selected');
  const res = ctx.result;
  const label = el('input', { type: 'text', 'data-key': `label-${c.id}`, 'data-testid': 'cable-label' });
  const hexIn = el('input', { type: 'text', class: 'hex', 'data-key': `hex-${c.id}`, 'data-testid': 'cable-hex' });
  const len = el('input', { type: 'number', min: '0', step: '1', 'data-key': `len-${c.id}`, 'data-testid': 'cable-length' });
  const swatch = el('button', { type: 'button', class: 'swatch', 'data-testid': 'cable-pick', title: "pick this cable's colour on the photo" });
  const exclude = el('input', { type: 'checkbox', 'data-testid': 'cable-exclude', title: 'exclude from the estimation' });
  const remove = el('button', { type: 'button', 'data-testid': 'cable-remove', title: 'remove' }, '✕');
  const handle = el('span', { class: 'handle', draggable: 'true', title: 'drag to reorder' }, '⠿');
  const statusCell = el('td', {}, remove, ' ', el('span', { class: res ? `status-${res.status}` : '', 'data-testid': 'cable-status' }, res ? res.status : ''));
  if (res?.shares_curve_with)
    statusCell.append(' ', el('span', { class: 'status-uncertain', 'data-testid': 'cable-shared', title: sharesCurveText(res.shares_curve_with) }, 'shared'));
  if (res?.start_hidden) statusCell.append(' ', el('span', { class: 'status-uncertain', 'data-testid': 'cable-start-hidden', title: START_HIDDEN_TEXT }, 'start hidden'));
  if (res?.occluded) statusCell.append(' ', el('span', { class: 'status-uncertain', 'data-testid': 'cable-occluded', title: OCCLUDED_TEXT }, 'under something'));
  tr.append(el('td', {}, handle), el('td', {}, label), el('td', {}, swatch, ' ', hexIn), el('td', {}, len), el('td', {}, exclude), statusCell);
  label.value = c.label;
  hexIn.value = hex(c.color_rgb);
  len.value = c.length_mm === null ? '' : String(c.length_mm);
  swatch.style.background = hex(c.color_rgb);
  if (ctx.picking) swatch.classList.add('picking');
  exclude.checked = c.excluded;

  tr.addEventListener('click', (ev) => {
    if ((ev.target as HTMLElement).closest('input,button')) return;
    ctx.select();
  });
  label.addEventListener('change', () => ctx.edit({ label: label.value }));
  hexIn.addEventListener('change', () => {
    const rgb = fromHex(hexIn.value);
    if (!rgb) {
      ctx.refuse(`colour of ${c.id}: "${hexIn.value}" is not a colour like #a0b1c2`);
      hexIn.value = hex(c.color_rgb);
      return;
    }
    ctx.edit({ color_rgb: rgb });
  });
  len.addEventListener('change', () => {
    const v = len.value.trim() === '' ? null : Number(len.value);
    if (v !== null && !(v > 0)) {
      ctx.refuse(`length of ${c.id} must be a positive number of mm, or empty for "to the image end"`);
      len.value = c.length_mm === null ? '' : String(c.length_mm);
      return;
    }
    ctx.edit({ length_mm: v });
  });
  exclude.addEventListener('change', () => ctx.edit({ excluded: exclude.checked }));
  swatch.addEventListener('click', () => ctx.pick());
  remove.addEventListener('click', () => ctx.remove());
  // Drag to reorder (HTML drag and drop on the handle, drop on any row).
  handle.addEventListener('dragstart', (ev) => {
    ev.dataTransfer!.setData('text/x-cable-index', String(index));
    ev.dataTransfer!.effectAllowed = 'move';
  });
  dropZone(tr, 'text/x-cable-index', 'drop-target', (data) => {
    const from = Number(data.getData('text/x-cable-index'));
    if (Number.isInteger(from)) ctx.move(from);
  });
  return tr;
}

/** The details of an estimated cable: status, time, problems and the critique's history. */
export function cableDetails(res: CableResult): Node[] {
  const fixed = (v: number, digits: number) => v.toFixed(digits);
  const cells = (tag: 'td' | 'th', values: string[]) => el('tr', {}, ...values.map((v) => el(tag, {}, v)));
  const table = el(
    'table',
    { class: 'history' },
    cells('th', ['#', 'problem', 'action', 'thr1', 'thr2', 'thr3', 'depth', 'mp/mpc', 'lkh', '']),
    ...(res.history ?? []).map((h, i) =>
      cells('td', [String(i + 1), h.problem ?? '—', h.action ?? '—', fixed(h.params.thr1, 0), fixed(h.params.thr2, 2), fixed(h.params.thr3, 2), fixed(h.params.ws_depth, 1), `${h.mp}/${h.mpc}`, fixed(h.line_likelihood, 2), h.reverted ? 'reverted' : '']),
    ),
  );
  const by = res.algorithm ? `, by ${res.algorithm.toUpperCase()} from the start (the other algorithm's line missed the start or ran off its mask)` : '';
  const time = res.elapsed_ms !== undefined ? `, ${res.elapsed_ms.toFixed(1)} ms` : '';
  return [
    el('div', {}, el('b', {}, res.label ?? res.id), ` (${res.id}): `, el('span', { class: `status-${res.status}` }, res.status), `, ${res.iterations} iteration(s), ${res.polyline.length} points${by}${time}`),
    ...(res.error ? [el('div', { class: 'status-failed' }, res.error)] : []),
    ...(res.shares_curve_with ? [el('div', { class: 'status-uncertain' }, sharesCurveText(res.shares_curve_with))] : []),
    ...(res.start_hidden ? [el('div', { class: 'status-uncertain' }, START_HIDDEN_TEXT)] : []),
    ...(res.occluded ? [el('div', { class: 'status-uncertain' }, OCCLUDED_TEXT)] : []),
    ...(res.unsupported_share !== undefined ? [el('div', {}, `curve off its own mask: ${(100 * res.unsupported_share).toFixed(0)} %${res.unsupported_share > 0.25 ? ' (more than 25 %: not reported ok)' : ''}`)] : []),
    ...(res.free_tail_from_px ? [el('div', {}, `loop or U-turn past the fan-out: followed along its own tangent from (${res.free_tail_from_px.map((v) => Math.round(v)).join(', ')}), through ${res.junctions ?? 0} crossing(s) or branch(es), ended: ${res.end ?? '—'}`)] : []),
    ...(!res.free_tail_from_px && res.end ? [el('div', {}, `ended: ${res.end}, through ${res.junctions ?? 0} crossing(s) or branch(es)`)] : []),
    el('div', {}, `problems: ${res.problems.length ? res.problems.join(', ') : 'none'}`),
    table,
  ];
}
