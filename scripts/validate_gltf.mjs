// Validate .glb / .gltf files with the Khronos glTF validator; print one JSON line per file.
// Exit code 1 when any file has errors.
import fs from "node:fs";
import path from "node:path";
import validator from "gltf-validator";

let failed = false;
for (const file of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
  const issues = report.issues;
  const errors = issues.messages.filter((m) => m.severity === 0).map((m) => `${m.code}: ${m.message} (${m.pointer ?? ""})`);
  console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, messages: errors.slice(0, 5) }));
  if (issues.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
