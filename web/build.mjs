// Bundles the report page: node build.mjs [--out DIR] (default dist/) writes
// cohandle-report.js (one IIFE with three.js and Chart.js inside) and cohandle-report.css.
// The CMake build runs the esbuild command line itself (web/CMakeLists.txt); this script is the
// same bundle for working on web/ with `npm ci && npm run build`.
import * as esbuild from 'esbuild';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const at = process.argv.indexOf('--out');
const out = at > 0 ? path.resolve(process.argv[at + 1]) : path.join(here, 'dist');
await esbuild.build({
  entryPoints: [path.join(here, 'src', 'report.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  legalComments: 'eof',
  outfile: path.join(out, 'cohandle-report.js'),
  logLevel: 'warning',
});
console.log(`bundle in ${out}`);
