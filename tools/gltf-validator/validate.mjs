#!/usr/bin/env node
// Validates glTF 2.0 files (.gltf or .glb) with the Khronos glTF validator and prints every
// issue it reports. Exit status: 0 when no file has an error (warnings, infos and hints are
// printed but do not fail), 1 when some file has an error or cannot be read, 2 on bad usage.
//
// Usage: node tools/gltf-validator/validate.mjs FILE.glb FILE.gltf ...
// Install first: npm ci --prefix tools/gltf-validator

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { validateBytes, version } from 'gltf-validator';

const SEVERITY = ['error', 'warning', 'info', 'hint'];

/** Validates one file; returns its number of errors (1 if it cannot be read at all). */
async function validateFile(file) {
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (error) {
    console.log(`${file}: cannot read: ${error.message}`);
    return 1;
  }
  const report = await validateBytes(bytes, {
    uri: file,
    maxIssues: 0, // report everything, so a failing run shows all of it
    writeTimestamp: false,
    // External buffers (the .bin beside a .gltf) are loaded relative to the file, so that
    // their contents are validated too, not only the JSON.
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then(
        (data) => new Uint8Array(data),
      ),
  });
  const issues = report.issues;
  console.log(
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
      `${issues.numInfos} infos, ${issues.numHints} hints`,
  );
  for (const m of issues.messages) {
    let where = '';
    if (m.pointer) where = ` at ${m.pointer}`;
    else if (m.offset !== undefined) where = ` at byte ${m.offset}`;
    console.log(`  ${SEVERITY[m.severity] ?? m.severity} ${m.code}${where}: ${m.message}`);
  }
  return issues.numErrors;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf ...');
  process.exit(2);
}
console.log(`glTF validator ${version()}`);
let errors = 0;
for (const file of files) {
  try {
    errors += await validateFile(file);
  } catch (error) {
    // validateBytes rejects on input it cannot parse at all (not glTF, truncated GLB).
    console.log(`${file}: validation failed: ${error?.message ?? error}`);
    errors += 1;
  }
}
process.exit(errors > 0 ? 1 : 0);
