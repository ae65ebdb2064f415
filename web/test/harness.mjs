// What the browser tests share: their command line ([--node-modules DIR] [--chromium PATH]
// ARGS...), Debian's Chromium driven by playwright-core (no browser download), and the
// ok/FAIL lines with the "N passed, N failed" summary and exit code.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

// The options and the remaining arguments; exits 2 with `usage` when `accept(rest)` is false or
// Chromium is missing.
export function parseArgs(usage, accept) {
  const argv = process.argv.slice(2);
  let nodeModules = path.join(here, '..', 'node_modules');
  let chromiumPath = '/usr/bin/chromium';
  const rest = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--node-modules') nodeModules = argv[++i];
    else if (argv[i] === '--chromium') chromiumPath = argv[++i];
    else rest.push(argv[i]);
  }
  if (!accept(rest)) {
    console.error(`usage: ${usage}`);
    process.exit(2);
  }
  if (!fs.existsSync(chromiumPath)) {
    console.error(`no Chromium at ${chromiumPath}: apt-get install chromium (scripts/lib.sh does)`);
    process.exit(2);
  }
  return { nodeModules, chromiumPath, rest };
}

// A headless Chromium context in a fresh profile folder; `close()` ends it and removes the folder.
export async function launch({ nodeModules, chromiumPath }, options) {
  const require = createRequire(path.join(path.resolve(nodeModules), 'noop.js'));
  const { chromium } = require('playwright-core');
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'cohandle-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    ...options,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           // WebGL without a GPU: ANGLE on SwiftShader, the software renderer Chromium ships.
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  return {
    context,
    async close() {
      await context.close();
      fs.rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

let passed = 0, failed = 0;

// One check: prints "ok" or "FAIL" and what was checked.
export function check(ok, what) {
  if (ok) passed++;
  else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

// Prints the summary and exits: 0 when every check passed.
export function finish() {
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
}
