#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm gltf-validator) on files given on the command line.
// Prints one line per file: "<file>: errors E warnings W infos I hints H" and every error/warning.
// Exit status 0 when no file has errors or warnings; 1 otherwise; 2 on usage or I/O problems.
// --allow CODE (repeatable) turns issues with that code into acceptable ones (e.g. UNSUPPORTED_EXTENSION).
// --count CODE (repeatable) appends " CODE N" to the file's line, how many issues of any severity
// have that code (e.g. UNUSED_OBJECT, an info that never fails a file), and lists each of them.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const args = process.argv.slice(2);
const allow = new Set();
const counted = [];
const files = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--allow') allow.add(args[++i]);
  else if (args[i] === '--count') counted.push(args[++i]);
  else files.push(args[i]);
}
if (files.length === 0) {
  console.error('usage: validate-gltf.mjs [--allow CODE]... [--count CODE]... FILE...');
  process.exit(2);
}
let bad = false;
for (const file of files) {
  let data;
  try { data = new Uint8Array(fs.readFileSync(file)); } catch (e) { console.error(`${file}: ${e.message}`); process.exit(2); }
  const dir = path.dirname(file);
  const report = await validator.validateBytes(data, {
    uri: file,
    maxIssues: 1000,
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      fs.readFile(path.resolve(dir, decodeURIComponent(uri)), (err, buf) => err ? reject(err.toString()) : resolve(new Uint8Array(buf)));
    }),
  });
  const issues = report.issues;
  const serious = issues.messages.filter((m) => m.severity <= 1 && !allow.has(m.code));
  const counts = counted.map((code) => ` ${code} ${issues.messages.filter((m) => m.code === code).length}`).join('');
  console.log(`${file}: errors ${issues.numErrors} warnings ${issues.numWarnings} infos ${issues.numInfos} hints ${issues.numHints}${counts}`);
  const severities = ['error', 'warning', 'info', 'hint'];
  for (const m of issues.messages) {
    if (m.severity <= 1 || counted.includes(m.code)) console.log(`  ${severities[m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  if (serious.length > 0) bad = true;
}
process.exit(bad ? 1 : 0);
