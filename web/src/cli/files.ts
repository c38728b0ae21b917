// The command line's file edge: outputs that never replace an input and never appear half
// written, containment by path segments, file-system errors as sentences naming the path,
// and terminal lines that show data as text.

import { existsSync, mkdirSync, realpathSync, renameSync, statSync, unlinkSync, writeFileSync } from 'node:fs';
import { basename, dirname, isAbsolute, join, relative, resolve, sep } from 'node:path';

/** What a Node file-system error means, in words, naming the path. */
export function fsMessage(e: unknown, doing: string, path: string): string {
  const code = (e as NodeJS.ErrnoException | undefined)?.code;
  const why: Record<string, string> = {
    ENOENT: 'it does not exist',
    EISDIR: 'it is a folder, not a file',
    ENOTDIR: 'a part of the path is a file, not a folder',
    EACCES: 'permission denied',
    EPERM: 'permission denied',
    ENOSPC: 'the disk is full',
    EDQUOT: 'the disk quota is used up',
    EROFS: 'the file system is read-only',
    EEXIST: 'a file of that name is in the way',
    ENAMETOOLONG: 'the name is too long',
    EMFILE: 'too many files are open',
    EIO: 'the disk reported an input/output error',
  };
  return `${doing} ${path}: ${(code && why[code]) || (e as Error)?.message || String(e)}`;
}

/** The real path of `path`, or of its nearest existing ancestor joined with the rest, so an
 *  output that does not exist yet compares with inputs through symlinks too. */
function realish(path: string): string {
  const abs = resolve(path);
  if (existsSync(abs)) return realpathSync(abs);
  const parent = dirname(abs);
  return parent === abs ? abs : join(realish(parent), basename(abs));
}

/** Whether `path` lies inside `folder` (or is it, with `orItself`), by path segments (not
 *  by string prefix: `dist-x` is not inside `dist`), after symlinks. */
export function insideFolder(folder: string, path: string, orItself = false): boolean {
  const rel = relative(realish(folder), realish(path));
  if (rel === '') return orItself;
  return !isAbsolute(rel) && rel.split(sep)[0] !== '..';
}

/** Refuses outputs that resolve to an input, to each other, or to a folder. */
export function refuseOverwritingInputs(outputs: [string, string][], inputs: [string, string][]): void {
  const seen = new Map<string, string>();
  for (const [what, path] of inputs) seen.set(realish(path), what);
  for (const [what, path] of outputs) {
    const real = realish(path);
    const clash = seen.get(real);
    if (clash) throw new Error(`${what} ${path} is the same file as ${clash}: refusing to overwrite it`);
    if (existsSync(real) && statSync(real).isDirectory()) throw new Error(`${what} ${path} is a folder, not a file`);
    seen.set(real, what);
  }
}

let tmpCounter = 0;

/** Writes `data` to a temporary sibling of `path` and renames it over `path`: a reader sees
 *  the old file or the new one, never a partial one (a full disk leaves the old file). */
export function writeFileAtomic(path: string, data: string | Uint8Array): void {
  const dir = dirname(resolve(path));
  try {
    mkdirSync(dir, { recursive: true });
  } catch (e) {
    throw new Error(fsMessage(e, 'cannot create the folder', dir));
  }
  const tmp = join(dir, `.${basename(path)}.${process.pid}.${++tmpCounter}.tmp`);
  try {
    writeFileSync(tmp, data, { flag: 'wx' });
    renameSync(tmp, path);
  } catch (e) {
    try {
      unlinkSync(tmp);
    } catch {
      /* never created */
    }
    throw new Error(fsMessage(e, 'cannot write', path));
  }
}

/** One line of terminal output with every control character shown as an escape
 *  (C0, DEL, C1, and the bidirectional overrides that reorder what is seen). */
export function terminalLine(s: string): string {
  return s.replace(/[\u0000-\u001f\u007f-\u009f\u200e\u200f\u202a-\u202e\u2066-\u2069]/g, (c) => {
    const n = c.charCodeAt(0);
    return n === 0x09 ? '\\t' : n === 0x0a ? '\\n' : n === 0x0d ? '\\r' : `\\u{${n.toString(16)}}`;
  });
}

/** Runs `main` with the command line's arguments when the module at `moduleUrl` is the
 *  script Node was started with (not when it is imported), exiting with main's code. */
export function runWhenScript(moduleUrl: string, main: (argv: string[]) => Promise<number>): void {
  if (process.argv[1] && moduleUrl === new URL(`file://${process.argv[1]}`).href) void main(process.argv.slice(2)).then((code) => process.exit(code));
}

/** A generator's end: the files `write` wrote on one line (exit 0), or its error (exit 1). */
export async function reportWritten(write: () => Promise<string[]>): Promise<number> {
  try {
    console.log((await write()).join(', '));
    return 0;
  } catch (e) {
    console.error(`error: ${(e as Error).message}`);
    return 1;
  }
}
