// Shared helpers of the deploy tests: where the repository is, the npm tools
// (loaded only after checking they are installed, so a missing install fails
// with a message saying how to fix it), and small file and process helpers.
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { spawnSync } from "node:child_process";

export const testDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
export const repoRoot = path.resolve(testDir, "../..");

// loadTool imports an npm package from tests/deploy/node_modules; exits 1 with
// the set-up command when node_modules is missing (static imports would fail
// with a bare ERR_MODULE_NOT_FOUND before any code runs).
export async function loadTool(name) {
  requireTool(name);
  return import(name);
}

// requireTool exits 1 with the set-up command when an npm package is missing.
export function requireTool(name) {
  if (!fs.existsSync(path.join(testDir, "node_modules", name))) {
    console.error(
      `deploy tests: npm package '${name}' is not installed in tests/deploy/node_modules.\n` +
        "Install the test tools with: bash scripts/quickstart.sh setup " +
        "(runs npm ci --prefix tests/deploy)");
    process.exit(1);
  }
}

export function readRepoFile(relative) {
  return fs.readFileSync(path.join(repoRoot, relative), "utf8");
}

// run runs a command without a shell; returns {status, stdout, stderr}.
export function run(command, args, options = {}) {
  const r = spawnSync(command, args, { encoding: "utf8", maxBuffer: 64 << 20, ...options });
  if (r.error) return { status: -1, stdout: "", stderr: String(r.error.message) };
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}

// which returns the absolute path of a command on PATH, or null.
export function which(command) {
  for (const dir of (process.env.PATH || "").split(path.delimiter)) {
    const candidate = path.join(dir, command);
    try {
      fs.accessSync(candidate, fs.constants.X_OK);
      return candidate;
    } catch {
      // not in this directory
    }
  }
  return null;
}

// requireEnv returns an environment variable the CMake test registration sets.
export function requireEnv(name) {
  const value = process.env[name];
  if (!value) {
    console.error(`deploy tests: ${name} is not set (run the test through ctest -L deploy)`);
    process.exit(1);
  }
  return value;
}

// within fails instead of hanging when a step never happens (a guard, not a
// timing assertion).
export function within(promise, what, ms = 60_000) {
  let timer;
  const guard = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`no ${what} within ${ms / 1000} s`)), ms);
  });
  return Promise.race([promise, guard]).finally(() => clearTimeout(timer));
}
