// Bundles src/viewer.js with three.js into one IIFE script: node build.mjs OUTFILE
// (run by CMake; the npm packages come from 'npm ci', never from the network at build time).
import { build } from 'esbuild';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const outfile = process.argv[2];
if (!outfile) {
  console.error('usage: node build.mjs OUTFILE');
  process.exit(2);
}
await build({
  entryPoints: [path.join(here, 'src', 'viewer.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: 'es2020',
  outfile,
  logLevel: 'warning',
  legalComments: 'eof',  // keep three.js's licence notice in the page
});
