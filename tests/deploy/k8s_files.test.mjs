// deploy/k8s checked without kubectl: every manifest file and patch value is
// validated on its own, then each kustomization is assembled from its files
// (lib/k8s.mjs) and given the same checks as the kubectl rendering.
import test from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { KUSTOMIZATIONS, assemble, modelErrors, parseYamlDocuments, workingCopy } from "./lib/k8s.mjs";
import { defineChecks, overlayKind } from "./lib/k8s_checks.mjs";
import { repoRoot } from "./lib/tools.mjs";

const k8s = path.join(repoRoot, "deploy/k8s");
const yamlFiles = fs.readdirSync(k8s, { recursive: true }).filter((f) => /\.ya?ml$/.test(f)).sort();

test("every manifest file parses, and each object in it validates", async () => {
  let checked = 0;
  for (const file of yamlFiles) {
    const documents = parseYamlDocuments(fs.readFileSync(path.join(k8s, file), "utf8"), file);
    assert.ok(documents.length > 0, `${file} is empty`);
    for (const d of documents) {
      if (path.basename(file) === "kustomization.yaml") {
        assert.equal(d.kind, "Kustomization", file);
      } else if (Array.isArray(d)) {
        // An RFC 6902 patch: its values are checked after assembly below.
        for (const op of d) assert.ok(["add", "replace", "remove"].includes(op.op) && op.path.startsWith("/"), file);
      } else {
        assert.equal(await modelErrors(d), null, file);
        checked += 1;
      }
    }
  }
  assert.ok(checked >= 5, `only ${checked} objects found`);
});

test("the files check is live: a bad field type fails the schema", async () => {
  const [deployment] = parseYamlDocuments(fs.readFileSync(path.join(k8s, "base/deployment.yaml"), "utf8"), "x");
  deployment.spec.template.spec.containers[0].ports[0].containerPort = "grpc";
  assert.match(await modelErrors(deployment), /containerPort/);
});

console.log("# deploy/k8s checked from its files (kubectl kustomize is the deploy.k8s_rendered test)");
const copy = workingCopy();
for (const name of KUSTOMIZATIONS) {
  defineChecks(`${name} (files)`, () => assemble(path.join(copy, name)), overlayKind(name));
}
