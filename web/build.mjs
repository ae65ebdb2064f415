// Bundles the report page and the editor page: node build.mjs [--out DIR] (default dist/) writes
// cohandle-report.js (one IIFE with three.js and Chart.js inside), cohandle-report.css,
// cohandle-editor.js, cohandle-editor.css and editor.html.
// The CMake build runs the esbuild command line itself (web/CMakeLists.txt); this script is the
// same bundle for working on web/ with `npm ci && npm run build`.
import * as esbuild from 'esbuild';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const at = process.argv.indexOf('--out');
const out = at > 0 ? path.resolve(process.argv[at + 1]) : path.join(here, 'dist');
for (const page of ['report', 'editor']) {
  await esbuild.build({
    entryPoints: [path.join(here, 'src', `${page}.js`)],
    bundle: true,
    minify: true,
    format: 'iife',
    target: ['es2020'],
    legalComments: 'eof',
    outfile: path.join(out, `cohandle-${page}.js`),
    logLevel: 'warning',
  });
}
fs.copyFileSync(path.join(here, 'src', 'editor.html'), path.join(out, 'editor.html'));
console.log(`bundle in ${out}`);
