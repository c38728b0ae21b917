// DOM helpers for the app: elements built through the DOM API only (data is never parsed
// as markup), lookups by id, and drop targets.

/** The page's element with this id. */
export const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** Accepts drops carrying `type`, marking the element with `cls` while something hovers. */
export function dropZone(el: HTMLElement, type: string, cls: string, onDrop: (data: DataTransfer) => void): void {
  el.addEventListener('dragover', (ev) => {
    if (!ev.dataTransfer?.types.includes(type)) return;
    ev.preventDefault();
    el.classList.add(cls);
  });
  el.addEventListener('dragleave', () => el.classList.remove(cls));
  el.addEventListener('drop', (ev) => {
    if (!ev.dataTransfer?.types.includes(type)) return;
    ev.preventDefault();
    el.classList.remove(cls);
    onDrop(ev.dataTransfer);
  });
}

/** An element with attributes set through the DOM and children appended as nodes or text:
 *  data from a spec, a result or a file is never parsed as markup. */
export function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string>, ...children: (Node | string)[]): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  e.append(...children);
  return e;
}
