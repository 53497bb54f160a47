// Runs the Khronos glTF validator (npm package gltf-validator, pinned in package.json) over every
// .gltf/.glb under the given folder (default scenes/). Prints one line per file with the counts of
// errors, warnings, infos and hints, then every error and warning message.
// Exit code 1 if any file has an error (warnings are reported but allowed), 2 if no file was found.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

const root = path.resolve(process.argv[2] || path.join(path.dirname(new URL(import.meta.url).pathname), "..", "scenes"));

function findAssets(dir) {
  const out = [];
  for (const entry of fs.readdirSync(dir, { withFileTypes: true }).sort((a, b) => a.name.localeCompare(b.name))) {
    const full = path.join(dir, entry.name);
    if (entry.isDirectory()) out.push(...findAssets(full));
    else if (/\.(gltf|glb)$/i.test(entry.name)) out.push(full);
  }
  return out;
}

const files = findAssets(root);
if (files.length === 0) {
  console.error(`validate-scenes: no .gltf/.glb files under ${root}`);
  process.exit(2);
}

const failed = [];
const totals = { errors: 0, warnings: 0, infos: 0, hints: 0 };
for (const file of files) {
  const rel = path.relative(process.cwd(), file);
  let report;
  try {
    report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 0,  // 0 = no limit
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          const resource = path.resolve(path.dirname(file), decodeURIComponent(uri));
          fs.readFile(resource, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
        }),
    });
  } catch (err) {
    console.log(`FAIL  ${rel}: the validator could not read the file: ${err}`);
    failed.push(rel);
    totals.errors++;
    continue;
  }
  const issues = report.issues;
  const counts = { errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos, hints: issues.numHints };
  for (const k of Object.keys(totals)) totals[k] += counts[k];
  const status = counts.errors > 0 ? "FAIL" : counts.warnings > 0 ? "WARN" : "ok  ";
  console.log(`${status}  ${rel}: ${counts.errors} errors, ${counts.warnings} warnings, ${counts.infos} infos, ${counts.hints} hints`);
  for (const msg of issues.messages) {
    if (msg.severity > 1) continue;  // 0 error, 1 warning, 2 info, 3 hint
    console.log(`        ${msg.severity === 0 ? "error" : "warning"} ${msg.code} at ${msg.pointer || "(file)"}: ${msg.message}`);
  }
  if (counts.errors > 0) failed.push(rel);
}

console.log(`\n${files.length} files: ${totals.errors} errors, ${totals.warnings} warnings, ${totals.infos} infos, ${totals.hints} hints`);
if (failed.length > 0) {
  console.log(`Files with errors (${failed.length}):`);
  for (const f of failed) console.log(`  ${f}`);
  process.exit(1);
}
