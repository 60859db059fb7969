// The TLS overlay as its pod would run it: the overlay's ConfigMap as the
// server's environment, its Secrets written where the pod mounts them (made by
// make-secrets.sh, as a user would), then each exec probe exactly as the
// manifest writes it. The paths under the mounts and the port are the only
// things rewritten (to a temporary folder and the port the server got).
import test from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import readline from "node:readline";
import { spawn } from "node:child_process";
import { assemble, workingCopy } from "./lib/k8s.mjs";
import { requireEnv, run, within } from "./lib/tools.mjs";

const cli = requireEnv("OGSKEL_CLI");
const serverBinary = requireEnv("OGSKEL_SERVER");

function only(objects, kind, name) {
  const found = objects.filter((o) => o.kind === kind && (!name || o.metadata.name === name));
  assert.equal(found.length, 1, `${kind} ${name ?? ""}: ${found.length} objects`);
  return found[0];
}

test("the TLS overlay's server refuses plaintext and tokenless calls, and its exec probes pass", async () => {
  const objects = assemble(path.join(workingCopy(), "overlays/tls"));
  const pod = only(objects, "Deployment").spec.template;
  const container = pod.spec.containers[0];
  const configName = container.envFrom.find((e) => e.configMapRef).configMapRef.name;
  const config = only(objects, "ConfigMap", configName).data;

  // The pod's file system: every Secret volume at its mount path.
  const root = fs.mkdtempSync(path.join(os.tmpdir(), "ogskel-tls-overlay-"));
  process.on("exit", () => fs.rmSync(root, { recursive: true, force: true }));
  const mounts = [];
  for (const mount of container.volumeMounts ?? []) {
    const volume = pod.spec.volumes.find((v) => v.name === mount.name);
    if (!volume?.secret) continue;
    const secret = only(objects, "Secret", volume.secret.secretName);
    const dir = path.join(root, mount.mountPath);
    fs.mkdirSync(dir, { recursive: true });
    for (const [key, value] of Object.entries(secret.data ?? {})) {
      fs.writeFileSync(path.join(dir, key), Buffer.from(value.replace(/\s/g, ""), "base64"), { mode: 0o600 });
    }
    mounts.push(mount.mountPath);
  }
  assert.ok(mounts.length > 0, "the overlay mounts no Secret");
  const local = (value) => {
    for (const m of mounts) if (value.startsWith(m + "/")) return path.join(root, value);
    return value;
  };

  const env = {
    ...Object.fromEntries(Object.entries(process.env).filter(([k]) => !k.startsWith("OGSKEL_"))),
    ...Object.fromEntries(Object.entries(config).map(([k, v]) => [k, local(v)])),
    OGSKEL_ADDRESS: "127.0.0.1:0",
    OGSKEL_METRICS_ADDRESS: "",
    OGSKEL_LOG_FORMAT: "json",
  };
  assert.ok(env.OGSKEL_TLS_CERT && env.OGSKEL_AUTH_TOKEN_FILE, "the overlay sets no TLS certificate or token");
  const child = spawn(serverBinary, [], { env, stdio: ["ignore", "ignore", "pipe"] });
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  const lines = [];
  const started = new Promise((resolve, reject) => {
    readline.createInterface({ input: child.stderr }).on("line", (line) => {
      lines.push(line);
      try {
        const e = JSON.parse(line);
        if (e.event === "start") resolve(e);
      } catch {
        // a non-JSON line would be reported with the rest of the log
      }
    });
    child.on("exit", () => reject(new Error(`server exited before starting:\n${lines.join("\n")}`)));
  });
  try {
    const start = await within(started, "the server's start event");
    assert.equal(start.tls, true);
    assert.equal(start.auth, true);
    const address = `127.0.0.1:${start.port}`;

    for (const name of ["startupProbe", "readinessProbe", "livenessProbe"]) {
      const argv = container[name].exec.command.map(local);
      assert.equal(argv[0], "ogskel");
      const i = argv.indexOf("--server");
      argv[i + 1] = address;
      const r = run(cli, argv.slice(1));
      assert.equal(r.status, 0, `${name} (${argv.join(" ")}) failed:\n${r.stdout}${r.stderr}`);
    }
    // TLS is really on: a plaintext health check does not get through.
    const plain = run(cli, ["health", "--server", address, "--timeout", "5"]);
    assert.notEqual(plain.status, 0, "plaintext health answered by a TLS server");
    // The token is really required, and the mounted one is accepted.
    const ca = local("/etc/ogskel/tls/ca.crt");
    const noToken = run(cli, ["server-info", "--server", address, "--tls-ca", ca, "--timeout", "10"]);
    assert.equal(noToken.status, 1, noToken.stdout + noToken.stderr);
    assert.match(noToken.stderr, /token/);
    const withToken = run(cli, ["server-info", "--server", address, "--tls-ca", ca, "--timeout", "10",
                                "--auth-token-file", env.OGSKEL_AUTH_TOKEN_FILE]);
    assert.equal(withToken.status, 0, withToken.stdout + withToken.stderr);
    // No secret reaches the log.
    const token = fs.readFileSync(env.OGSKEL_AUTH_TOKEN_FILE, "utf8").trim();
    assert.ok(token.length > 0 && !lines.join("\n").includes(token), "the token appears in the log");

    child.kill("SIGTERM");
    const { code } = await within(exited, "the exit after SIGTERM");
    assert.equal(code, 0, lines.join("\n"));
  } finally {
    child.kill("SIGKILL");
  }
});
