// deploy/k8s/overlays/tls/make-secrets.sh as a user runs it: extra names for
// clients outside the cluster go into the server certificate, the CA's key is
// kept outside the repository tree (and reused), existing secrets are never
// overwritten, and a bad name or a CA folder inside the repository is refused.
import test from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { repoRoot, run } from "./lib/tools.mjs";

const script = path.join(repoRoot, "deploy/k8s/overlays/tls/make-secrets.sh");

function tempDir() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "ogskel-make-secrets-"));
  process.on("exit", () => fs.rmSync(dir, { recursive: true, force: true }));
  return dir;
}

function makeSecrets(args, env) {
  return run("bash", [script, ...args], { env: { ...process.env, ...env } });
}

function sans(cert) {
  const r = run("openssl", ["x509", "-in", cert, "-noout", "-ext", "subjectAltName"]);
  assert.equal(r.status, 0, r.stderr);
  return r.stdout.split("\n").slice(1).join("").split(",").map((s) => s.trim().replace("IP Address:", "IP:"));
}

test("extra names go into the certificate; the CA key stays outside the secrets and is reused", () => {
  const dir = tempDir();
  const env = { OGSKEL_SECRETS_DIR: path.join(dir, "secrets"), OGSKEL_CA_DIR: path.join(dir, "ca") };
  const r = makeSecrets(["prod", "ogskel.example.com", "203.0.113.7"], env);
  assert.equal(r.status, 0, r.stderr);
  const names = sans(path.join(dir, "secrets/tls.crt"));
  for (const name of ["DNS:ogskel.example.com", "IP:203.0.113.7", "DNS:ogskel-headless.prod.svc", "IP:127.0.0.1"]) {
    assert.ok(names.includes(name), `${name} not in ${names}`);
  }
  assert.deepEqual(fs.readdirSync(path.join(dir, "secrets")).sort(), ["auth-token", "ca.crt", "tls.crt", "tls.key"]);
  const caKey = path.join(dir, "ca/ca.key");
  assert.ok(fs.existsSync(caKey), "no CA key kept");
  assert.equal(fs.statSync(caKey).mode & 0o777, 0o600);
  assert.equal(fs.statSync(path.join(dir, "ca")).mode & 0o777, 0o700);

  // Run again into new secrets: signed by the same CA.
  const again = makeSecrets(["prod"], { ...env, OGSKEL_SECRETS_DIR: path.join(dir, "secrets2") });
  assert.equal(again.status, 0, again.stderr);
  const verify = run("openssl", ["verify", "-CAfile", path.join(dir, "secrets/ca.crt"),
                                 path.join(dir, "secrets2/tls.crt")]);
  assert.equal(verify.status, 0, verify.stdout + verify.stderr);
});

test("existing secrets are kept, bad names and a CA folder in the repository refused", () => {
  const dir = tempDir();
  const env = { OGSKEL_SECRETS_DIR: path.join(dir, "secrets"), OGSKEL_CA_DIR: path.join(dir, "ca") };
  assert.equal(makeSecrets(["prod"], env).status, 0);
  const token = fs.readFileSync(path.join(dir, "secrets/auth-token"), "utf8");
  const twice = makeSecrets(["prod"], env);
  assert.equal(twice.status, 1);
  assert.match(twice.stderr, /exists/);
  assert.equal(fs.readFileSync(path.join(dir, "secrets/auth-token"), "utf8"), token);

  const bad = makeSecrets(["prod", "not a name"], { ...env, OGSKEL_SECRETS_DIR: path.join(dir, "s2") });
  assert.equal(bad.status, 2);
  assert.match(bad.stderr, /neither a DNS name nor an IP address/);

  const inRepo = path.join(repoRoot, "deploy/k8s/overlays/tls/ca-test");
  const refused = makeSecrets(["prod"], { OGSKEL_SECRETS_DIR: path.join(dir, "s3"), OGSKEL_CA_DIR: inRepo });
  assert.equal(refused.status, 2, refused.stderr);
  assert.match(refused.stderr, /inside the repository/);
  assert.ok(!fs.existsSync(inRepo), "a CA folder was made in the repository");
});
