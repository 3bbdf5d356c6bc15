// Validates glTF files with the Khronos glTF validator (npm package gltf-validator).
// Usage: node tools/validate_gltf.mjs FILE.glb [...]
// Prints the validator's counts and every error and warning; exits 1 if any file has an error
// (or cannot be read), 0 otherwise. Warnings and infos are reported, not fatal.
import { readFile } from 'node:fs/promises';
import { basename } from 'node:path';
import validator from 'gltf-validator';

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node tools/validate_gltf.mjs FILE.glb [...]');
  process.exit(2);
}
let failed = false;
for (const file of files) {
  let report;
  try {
    const bytes = new Uint8Array(await readFile(file));
    report = await validator.validateBytes(bytes, {
      uri: basename(file),
      maxIssues: 200,
      // External resources (the audio referenced from asset.extras) are not glTF resources.
      externalResourceFunction: () => Promise.reject(new Error('external resources not loaded')),
    });
  } catch (e) {
    console.error(`${file}: cannot validate: ${e.message ?? e}`);
    failed = true;
    continue;
  }
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ` +
              `${numHints} hints; ${report.info?.animationCount ?? 0} animations, ` +
              `morph targets: ${report.info?.hasMorphTargets ? 'yes' : 'no'}, ` +
              `${report.info?.totalVertexCount ?? '?'} vertices`);
  for (const m of report.issues.messages) {
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'ERROR' : 'WARNING'} ${m.code} at ${m.pointer ?? '-'}: ${m.message}`);
  }
  if (numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
