// The free-cable table (issue 16), `free-table.ts`, on its own.
//   npm run bench:free [-- --first 0 --per-group 30 --out DIR --save FILE --no-critique --paper]

import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { loadEngine } from '../../web/src/engine/node.ts';
import { freeTable } from './free-table.ts';

const { values } = parseArgs({ options: { first: { type: 'string' }, 'per-group': { type: 'string' }, out: { type: 'string' }, save: { type: 'string' }, 'no-critique': { type: 'boolean' }, paper: { type: 'boolean' } } });
const dir = join(values.out ?? join(import.meta.dirname, '..', '..', 'bench-out'), 'free-scenes');
const table = await freeTable(await loadEngine(), dir, Number(values.first ?? 0), Number(values['per-group'] ?? 30), { critique: !values['no-critique'], paper: values.paper === true });
console.log(`\n${table.lines.join('\n')}`);
if (values.save) writeFileSync(values.save, JSON.stringify(table.records));
