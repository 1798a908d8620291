// Validate glTF/GLB files with the Khronos glTF validator (npm "gltf-validator").
// Usage: node tests/validate_gltf.mjs file.glb [...]
// Prints one JSON line per file: {file, errors, warnings, infos, hints, messages};
// exits 1 when any file has errors.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

let failed = 0;
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const issues = report.issues;
  const severity = ["Error", "Warning", "Info", "Hint"];
  console.log(JSON.stringify({
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    hints: issues.numHints,
    messages: issues.messages.map((m) => `${severity[m.severity]} ${m.code} ${m.pointer ?? ""} ${m.message}`),
  }));
  if (issues.numErrors > 0) failed++;
}
process.exit(failed ? 1 : 0);
