// The .glb of `aer export` through the Khronos glTF validator (npm gltf-validator, pinned in
// web/package.json): 0 errors and 0 warnings (infos allowed: the validator cannot look inside
// EXT_meshopt_compression, and the weight parts are accessors no mesh uses), for the generated
// models, every odd file of tests/data/odd and the coloured models of tests/data/appearance,
// compressed and not. Also: the copy of
// meshoptimizer's decoder that pages embed (web/vendor) is the pinned npm package's.
//
//   node tests/web/validate_gltf.mjs AER_BINARY WORK_DIR
import { execFileSync } from "node:child_process";
import { mkdirSync, readdirSync, readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, "..", "..");
const modules = join(root, "web", "node_modules");
let validateBytes;
try {
  ({ validateBytes } = await import(join(modules, "gltf-validator", "module.mjs")));
} catch (e) {
  console.error("validate_gltf: web/node_modules/gltf-validator is missing: run make deps (" +
                e.message + ")");
  process.exit(1);
}
const [aer, work] = process.argv.slice(2);
mkdirSync(work, { recursive: true });
const failures = [];

const vendored = readFileSync(join(root, "web", "vendor", "meshopt_decoder.mjs"));
const pinned = readFileSync(join(modules, "meshoptimizer", "meshopt_decoder.mjs"));
if (!vendored.equals(pinned))
  failures.push("web/vendor/meshopt_decoder.mjs differs from the npm package of web/package.json");

const run = (...args) => execFileSync(aer, args.map(String), { stdio: ["ignore", "pipe", "pipe"] });
const inputs = [];
run("gen", "terrain", "--faces", 5000, "-o", join(work, "terrain.ply"));
run("gen", "relief-sphere", "--faces", 5000, "-o", join(work, "sphere.ply"));
inputs.push(join(work, "terrain.ply"), join(work, "sphere.ply"));
const odd = join(root, "tests", "data", "odd");
for (const name of readdirSync(odd).sort())
  if (/\.(ply|obj|off|stl|gltf)$/.test(name)) inputs.push(join(odd, name));
// SPEC §11: models with their own colours and textures (COLOR_0, TEXCOORD_0, images, samplers).
const appearance = join(root, "tests", "data", "appearance");
for (const name of readdirSync(appearance).sort())
  if (/\.glb$/.test(name)) inputs.push(join(appearance, name));

let checked = 0;
for (const input of inputs) {
  const base = input.split("/").pop().replace(/\.[^.]+$/, "");
  for (const compress of [true, false]) {
    const out = join(work, `${base}${compress ? "" : "-plain"}.glb`);
    try {
      run("export", input, "-o", out, ...(compress ? [] : ["--no-compress"]));
    } catch (e) {
      failures.push(`${input}: aer export failed: ${e.stderr}`);
      continue;
    }
    const report = await validateBytes(new Uint8Array(readFileSync(out)));
    const { numErrors, numWarnings } = report.issues;
    const bad = report.issues.messages.filter((m) => m.severity <= 1);
    console.log(`${out.split("/").pop().padEnd(40)} errors ${numErrors}  warnings ${numWarnings}` +
                `  infos ${report.issues.numInfos}`);
    if (numErrors > 0 || numWarnings > 0)
      failures.push(`${out}: ` + bad.map((m) => `${m.code} ${m.message} ${m.pointer ?? ""}`).join("; "));
    const bytes = readFileSync(out);
    const doc = JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString("utf8"));
    const required = doc.extensionsRequired ?? [];
    if (compress !== required.includes("EXT_meshopt_compression"))
      failures.push(`${out}: extensionsRequired ${JSON.stringify(required)}`);
    ++checked;
  }
}
if (failures.length) {
  console.error("validate_gltf: failed:\n  " + failures.join("\n  "));
  process.exit(1);
}
console.log(`validate_gltf: ${checked} files, 0 errors, 0 warnings`);
