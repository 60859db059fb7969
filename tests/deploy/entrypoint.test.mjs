// The image's ENTRYPOINT as PID 1: in a new PID namespace (unshare, as in a
// container without an init), ogskel-server with the image's ENV serves health,
// and on SIGTERM drains and exits 0. PID 1 gets no default signal actions, so
// this holds only because the server blocks SIGTERM and takes it with sigwait().
import test from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import readline from "node:readline";
import { spawn } from "node:child_process";
import { requireEnv, run, which, within } from "./lib/tools.mjs";
import { execForm, instructionsOf, parseDockerfile } from "./lib/dockerfile.mjs";

const cli = requireEnv("OGSKEL_CLI");
const server = requireEnv("OGSKEL_SERVER");
if (!which("unshare")) {
  console.error("entrypoint: 'unshare' (util-linux) not found; apt-get install util-linux");
  process.exit(1);
}

const runtime = parseDockerfile().stages.at(-1);
const entrypoint = execForm(instructionsOf(runtime, "ENTRYPOINT")[0].args);
const imageEnv = Object.fromEntries(instructionsOf(runtime, "ENV").flatMap((e) => e.words)
  .map((w) => [w.slice(0, w.indexOf("=")), w.slice(w.indexOf("=") + 1)]));

test("ENTRYPOINT ogskel-server as PID 1 serves, then drains and exits 0 on SIGTERM", async () => {
  assert.equal(entrypoint[0], path.basename(server));
  const env = {
    ...Object.fromEntries(Object.entries(process.env).filter(([k]) => !k.startsWith("OGSKEL_"))),
    ...imageEnv,
    // Loopback and a free port instead of the image's 0.0.0.0:50051 and :9090.
    OGSKEL_ADDRESS: "127.0.0.1:0",
    OGSKEL_METRICS_ADDRESS: "",
  };
  // --map-root-user: a PID namespace without being root; --kill-child: no orphan.
  const child = spawn("unshare", ["--user", "--map-root-user", "--pid", "--fork", "--kill-child",
                                  server, ...entrypoint.slice(1)], { env, stdio: ["ignore", "pipe", "pipe"] });
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  const lines = [];
  let stdout = "";
  child.stdout.on("data", (d) => { stdout += d; });
  const events = readline.createInterface({ input: child.stderr });  // spdlog writes to stderr
  const started = new Promise((resolve, reject) => {
    events.on("line", (line) => {
      lines.push(line);
      try {
        const e = JSON.parse(line);  // OGSKEL_LOG_FORMAT=json from the image's ENV
        if (e.event === "start") resolve(e);
      } catch {
        reject(new Error(`not a JSON log line: ${line}`));
      }
    });
    child.on("exit", () => reject(new Error(`server exited before starting: ${lines.join("\n")}`)));
  });
  try {
    const start = await within(started, "the server's start event");
    assert.ok(start.port > 0);
    // The server process is PID 1 of its namespace.
    const children = fs.readFileSync(`/proc/${child.pid}/task/${child.pid}/children`, "utf8").trim().split(/\s+/);
    assert.equal(children.length, 1);
    const nspid = fs.readFileSync(`/proc/${children[0]}/status`, "utf8").match(/^NSpid:\s+(.*)$/m)[1].split(/\s+/);
    assert.equal(nspid.at(-1), "1", "the server is not PID 1 in its namespace");
    const health = run(cli, ["health", "--server", `127.0.0.1:${start.port}`, "--timeout", "10"]);
    assert.equal(health.status, 0, health.stdout + health.stderr);
    process.kill(Number(children[0]), "SIGTERM");
    const { code, signal } = await within(exited, "the exit after SIGTERM");
    assert.deepEqual({ code, signal }, { code: 0, signal: null }, lines.join("\n") + stdout);
    const seen = lines.map((l) => JSON.parse(l).event);
    assert.ok(seen.includes("drain") && seen.at(-1) === "stopped", `events: ${seen}`);
  } finally {
    child.kill("SIGKILL");
  }
});
