// The Kubernetes manifests of deploy/k8s as lists of objects, two ways:
// rendered by `kubectl kustomize`, or assembled from the files themselves
// (resources, generators, images, RFC 6902 patches: exactly the features the
// kustomizations use; any other kustomization key is an error, so this never
// silently reads less than kubectl would). Plus validation of each object
// against its Kubernetes schema (npm kubernetes-models).
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { loadTool, repoRoot, requireTool, run } from "./tools.mjs";

const YAML = await loadTool("yaml");
requireTool("kubernetes-models");

export const KUSTOMIZATIONS = ["base", "overlays/tls", "overlays/external"];

// YAML 1.1 as kustomize reads it (0440 is octal there).
export function parseYamlDocuments(text, file) {
  return YAML.parseAllDocuments(text, { version: "1.1", uniqueKeys: true }).map((doc) => {
    if (doc.errors.length > 0) throw new Error(`${file}: ${doc.errors[0].message}`);
    return doc.toJS();
  }).filter((o) => o !== null);
}

function readYaml(file) {
  return parseYamlDocuments(fs.readFileSync(file, "utf8"), file);
}

// workingCopy copies deploy/k8s to a temporary folder and makes the TLS
// overlay's secret files there with its own make-secrets.sh, as a user would.
export function workingCopy() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "ogskel-k8s-"));
  process.on("exit", () => fs.rmSync(dir, { recursive: true, force: true }));
  fs.cpSync(path.join(repoRoot, "deploy/k8s"), dir, {
    recursive: true,
    filter: (src) => !src.includes(`${path.sep}secrets`),
  });
  // The CA's key goes outside the copy (make-secrets.sh never writes it
  // beside the manifests), into a folder of the test's own.
  const r = run("bash", [path.join(dir, "overlays/tls/make-secrets.sh"), "ogskel-test", "ogskel.example.com"],
                { env: { ...process.env, OGSKEL_CA_DIR: fs.mkdtempSync(path.join(os.tmpdir(), "ogskel-ca-")) } });
  if (r.status !== 0) throw new Error(`make-secrets.sh failed: ${r.stderr}`);
  return dir;
}

export function renderWithKubectl(kubectl, dir) {
  const r = run(kubectl, ["kustomize", dir]);
  if (r.status !== 0) throw new Error(`kubectl kustomize ${dir} failed: ${r.stderr}`);
  return parseYamlDocuments(r.stdout, `kubectl kustomize ${dir}`);
}

const KNOWN_KEYS = new Set(["apiVersion", "kind", "resources", "images", "configMapGenerator",
                            "secretGenerator", "patches"]);

function generated(kind, generator, dir, existing) {
  const data = {};
  for (const literal of generator.literals ?? []) {
    const at = literal.indexOf("=");
    data[literal.slice(0, at)] = literal.slice(at + 1);
  }
  for (const entry of generator.files ?? []) {
    const [key, file] = entry.includes("=") ? entry.split("=") : [path.basename(entry), entry];
    const content = fs.readFileSync(path.join(dir, file));
    data[key] = kind === "Secret" ? content.toString("base64") : content.toString("utf8");
  }
  for (const key of Object.keys(generator)) {
    if (!["name", "literals", "files", "options", "behavior", "type"].includes(key)) {
      throw new Error(`${dir}: generator key '${key}' not understood by the file check`);
    }
  }
  if (generator.behavior === "merge") {
    if (!existing) throw new Error(`${dir}: ${generator.name} merges into nothing`);
    Object.assign(existing.data, data);
    return null;
  }
  const object = { apiVersion: "v1", kind, metadata: { name: generator.name }, data };
  if (generator.options?.labels) object.metadata.labels = { ...generator.options.labels };
  if (kind === "Secret") object.type = generator.type ?? "Opaque";
  return object;
}

// JSON pointer helpers for the patches (RFC 6901 escapes).
function pointer(p) {
  return p.split("/").slice(1).map((s) => s.replaceAll("~1", "/").replaceAll("~0", "~"));
}

export function applyJsonPatch(object, operations, where) {
  for (const op of operations) {
    const keys = pointer(op.path);
    const last = keys.pop();
    let parent = object;
    for (const k of keys) {
      parent = parent?.[Array.isArray(parent) ? Number(k) : k];
      if (parent === undefined) throw new Error(`${where}: ${op.op} ${op.path}: no such path`);
    }
    const index = Array.isArray(parent) ? (last === "-" ? parent.length : Number(last)) : last;
    if (op.op === "add") {
      if (Array.isArray(parent)) parent.splice(index, 0, structuredClone(op.value));
      else parent[index] = structuredClone(op.value);
    } else if (op.op === "replace") {
      if (!(index in parent)) throw new Error(`${where}: replace ${op.path}: nothing to replace`);
      parent[index] = structuredClone(op.value);
    } else if (op.op === "remove") {
      if (!(index in parent)) throw new Error(`${where}: remove ${op.path}: nothing to remove`);
      if (Array.isArray(parent)) parent.splice(index, 1);
      else delete parent[index];
    } else {
      throw new Error(`${where}: patch op '${op.op}' not understood by the file check`);
    }
  }
}

// assemble builds a kustomization's objects from its files.
export function assemble(dir) {
  const [k] = readYaml(path.join(dir, "kustomization.yaml"));
  for (const key of Object.keys(k)) {
    if (!KNOWN_KEYS.has(key)) throw new Error(`${dir}/kustomization.yaml: '${key}' not understood by the file check`);
  }
  const objects = [];
  for (const resource of k.resources ?? []) {
    const target = path.join(dir, resource);
    objects.push(...(fs.statSync(target).isDirectory() ? assemble(target) : readYaml(target)));
  }
  for (const [list, kind] of [[k.configMapGenerator, "ConfigMap"], [k.secretGenerator, "Secret"]]) {
    for (const g of list ?? []) {
      const existing = objects.find((o) => o.kind === kind && o.metadata.name === g.name);
      const object = generated(kind, g, dir, existing);
      if (object) objects.push(object);
    }
  }
  for (const image of k.images ?? []) {
    for (const o of objects) {
      for (const c of o.spec?.template?.spec?.containers ?? []) {
        if (c.image.split(":")[0] === image.name) c.image = `${image.newName ?? image.name}:${image.newTag}`;
      }
    }
  }
  for (const patch of k.patches ?? []) {
    const where = path.join(dir, patch.path);
    const targets = objects.filter((o) => o.kind === patch.target.kind && o.metadata.name === patch.target.name &&
                                          o.apiVersion === [patch.target.group, patch.target.version].filter(Boolean).join("/"));
    if (targets.length !== 1) throw new Error(`${where}: target matches ${targets.length} objects`);
    const [operations] = readYaml(where);
    if (!Array.isArray(operations)) throw new Error(`${where}: not a JSON patch (a list of operations)`);
    applyJsonPatch(targets[0], operations, where);
  }
  return objects;
}

// modelErrors validates an object with the kubernetes-models class of its
// apiVersion and kind; returns a message, or null when it is valid.
export async function modelErrors(object) {
  const { apiVersion, kind } = object ?? {};
  if (!apiVersion || !kind) return "object without apiVersion or kind";
  let module;
  try {
    module = await import(`kubernetes-models/${apiVersion}`);
  } catch {
    return `${apiVersion} is not a Kubernetes API version kubernetes-models knows`;
  }
  const Model = module[kind];
  if (typeof Model !== "function") return `${apiVersion} has no kind ${kind}`;
  // kustomize wraps base64 Secret data at 70 columns; the API server's decoder
  // (Go's encoding/base64) skips line breaks, the schema's "byte" format does not.
  if (kind === "Secret" && object.data) {
    object = structuredClone(object);
    for (const k of Object.keys(object.data)) object.data[k] = object.data[k].replace(/[\r\n]/g, "");
  }
  try {
    new Model(object).validate();
    return null;
  } catch (e) {
    return `${kind}/${object.metadata?.name}: ${e.message}`;
  }
}
