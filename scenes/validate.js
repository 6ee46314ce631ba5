#!/usr/bin/env node
// Run the Khronos glTF validator on the given files and print its findings.
//
//   npm install -g gltf-validator
//   NODE_PATH=$(npm root -g) node scenes/validate.js scenes/*.gltf
//
// Exits 1 if any file has an error or a warning (infos and hints are printed
// but allowed), 2 on a usage or load failure.
'use strict';

const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const SEVERITY = ['error', 'warning', 'info', 'hint'];

async function validateFile(file) {
  const data = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(data, {
    uri: file,
    maxIssues: 0, // no limit
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const p = path.resolve(path.dirname(file), decodeURIComponent(uri));
        fs.readFile(p, (err, bytes) => (err ? reject(err.toString()) : resolve(new Uint8Array(bytes))));
      }),
  });
  const issues = report.issues;
  console.log(
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
      `${issues.numInfos} infos, ${issues.numHints} hints` +
      (report.info ? ` (generator: ${report.info.generator}, ${report.info.drawCallCount} draw calls, ` +
        `${report.info.totalVertexCount} vertices, ${report.info.totalTriangleCount} triangles)` : ''),
  );
  for (const m of issues.messages) {
    console.log(`  [${SEVERITY[m.severity] || m.severity}] ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  return issues.numErrors + issues.numWarnings;
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error('usage: NODE_PATH=$(npm root -g) node scenes/validate.js FILE.gltf...');
    process.exit(2);
  }
  let failed = 0;
  for (const file of files) {
    if ((await validateFile(file)) > 0) failed += 1;
  }
  console.log(failed ? `${failed} of ${files.length} files have errors or warnings` : `all ${files.length} files valid`);
  process.exit(failed ? 1 : 0);
}

main().catch((e) => {
  console.error(e);
  process.exit(2);
});
