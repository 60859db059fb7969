// deploy/k8s as kubectl renders it: `kubectl kustomize` of the base and of each
// overlay (with secrets made by the overlay's make-secrets.sh), then the checks
// of lib/k8s_checks.mjs on every rendered object. Without kubectl this test
// exits 77 (ctest: skipped) and says so; deploy.k8s_files still checks the files.
import test from "node:test";
import assert from "node:assert/strict";
import path from "node:path";
import { KUSTOMIZATIONS, assemble, renderWithKubectl, workingCopy } from "./lib/k8s.mjs";
import { defineChecks, overlayKind } from "./lib/k8s_checks.mjs";
import { which } from "./lib/tools.mjs";

const kubectl = process.env.OGSKEL_KUBECTL ?? which("kubectl");
if (!kubectl) {
  console.log("kubectl not found: the kustomizations were NOT rendered. deploy.k8s_files validated " +
              "each manifest file on its own. Install kubectl (with kustomize) to run this check.");
  process.exit(77);
}
console.log(`# rendering with ${kubectl} kustomize`);
const copy = workingCopy();
for (const name of KUSTOMIZATIONS) {
  defineChecks(`${name} (kubectl)`, () => renderWithKubectl(kubectl, path.join(copy, name)), overlayKind(name));
}

// The file assembly that deploy.k8s_files checks (where kubectl is absent) must
// read the kustomizations as kubectl does: same objects, up to the generated
// name suffixes and the line breaks kustomize puts in base64.
function normalized(objects) {
  const renames = new Map();
  for (const o of objects) {
    if (o.kind === "ConfigMap" || o.kind === "Secret") {
      renames.set(o.metadata.name, o.metadata.name.replace(/-[a-z0-9]{10}$/, ""));
      for (const k of Object.keys(o.data ?? {})) o.data[k] = o.data[k].replace(/\n/g, "");
    }
  }
  let text = JSON.stringify(objects);
  for (const [from, to] of renames) text = text.replaceAll(`"${from}"`, `"${to}"`);
  const key = (o) => `${o.kind}/${o.metadata.name}`;
  return JSON.parse(text).sort((a, b) => key(a).localeCompare(key(b)));
}

for (const name of KUSTOMIZATIONS) {
  test(`${name}: the file assembly equals kubectl's rendering`, () => {
    const dir = path.join(copy, name);
    assert.deepStrictEqual(normalized(assemble(dir)), normalized(renderWithKubectl(kubectl, dir)));
  });
}
