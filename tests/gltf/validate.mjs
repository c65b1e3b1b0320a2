// Validates glTF files with the Khronos glTF validator (npm package `gltf-validator`).
//
// Usage: node validate.mjs FILE...
// Prints one line per file: `FILE errors=E warnings=W infos=I hints=H`, then one line per
// error or warning. Exit status: 0 if every file has no errors and no warnings, 1 if one
// has, 3 if the package cannot be found (locally or in `npm root -g`).
import { createRequire } from "node:module";
import { execSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { basename } from "node:path";

function loadValidator() {
  try {
    return createRequire(import.meta.url)("gltf-validator");
  } catch {
    try {
      const root = execSync("npm root -g", { encoding: "utf8" }).trim();
      return createRequire(root + "/")("gltf-validator");
    } catch {
      return null;
    }
  }
}

const validator = loadValidator();
if (validator === null) {
  console.log("missing: gltf-validator (npm install -g gltf-validator)");
  process.exit(3);
}

let clean = true;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: basename(file),
    maxIssues: 100,
  });
  const i = report.issues;
  console.log(
    `${file} errors=${i.numErrors} warnings=${i.numWarnings} infos=${i.numInfos} hints=${i.numHints}`,
  );
  for (const m of i.messages) {
    if (m.severity <= 1) console.log(`  ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  }
  if (i.numErrors > 0 || i.numWarnings > 0) clean = false;
}
process.exit(clean ? 0 : 1);
