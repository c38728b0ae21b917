// What survives a reload, in IndexedDB: a library of named harness specs (a harness type
// described once is reused on new photos) and the current session (photo, annotation, options).

import type { AnySpec } from '../contract/types.ts';
import type { Annotation } from './annotation.ts';

const DB = 'dlo-shape';
const SPECS = 'specs';
const SESSION = 'session';

export interface Session {
  photo: { name: string; bytes: Uint8Array } | null;
  annotation: Annotation;
  settings: unknown;
}

function open(): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const req = indexedDB.open(DB, 1);
    req.onupgradeneeded = () => {
      req.result.createObjectStore(SPECS);
      req.result.createObjectStore(SESSION);
    };
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('IndexedDB is not available'));
  });
}

async function tx<T>(store: string, mode: IDBTransactionMode, fn: (s: IDBObjectStore) => IDBRequest<T>): Promise<T> {
  const db = await open();
  try {
    return await new Promise<T>((resolve, reject) => {
      const t = db.transaction(store, mode);
      const req = fn(t.objectStore(store));
      t.oncomplete = () => resolve(req.result);
      t.onerror = () => reject(t.error ?? new Error('storage failed'));
      t.onabort = () => reject(t.error ?? new Error('storage aborted (quota?)'));
    });
  } finally {
    db.close();
  }
}

export const saveSpec = (name: string, spec: AnySpec) => tx(SPECS, 'readwrite', (s) => s.put(spec, name)).then(() => undefined);
export const loadSpec = (name: string) => tx<AnySpec | undefined>(SPECS, 'readonly', (s) => s.get(name));
export const deleteSpec = (name: string) => tx(SPECS, 'readwrite', (s) => s.delete(name)).then(() => undefined);
export const listSpecs = () => tx<IDBValidKey[]>(SPECS, 'readonly', (s) => s.getAllKeys()).then((k) => k.map(String).sort());

export const saveSession = (session: Session) => tx(SESSION, 'readwrite', (s) => s.put(session, 'current')).then(() => undefined);
export const loadSession = () => tx<Session | undefined>(SESSION, 'readonly', (s) => s.get('current'));
