// What ogskel-server really accepts: its flags (from --helpfull of the built
// binary, the section of server/main.cpp's flags, which --help names
// "ogskel-server") and the subset main.cpp reads from the
// environment (kFlagNames), so manifests cannot set a variable the server ignores.
import { readRepoFile, run } from "./tools.mjs";

// serverFlags returns the flag names (underscore form) that `ogskel-server
// --helpfull` lists for server/main.cpp (the section "Flags from ogskel-server:").
export function serverFlags(serverBinary) {
  const r = run(serverBinary, ["--helpfull"]);
  if (r.status !== 0 && r.status !== 1) {
    throw new Error(`${serverBinary} --helpfull failed (${r.status}): ${r.stderr}`);
  }
  const text = r.stdout + r.stderr;
  const flags = [];
  let inMain = false;
  for (const line of text.split("\n")) {
    const section = line.match(/^\s*Flags from (.*):$/);
    if (section) {
      inMain = section[1] === "ogskel-server";
      continue;
    }
    const flag = inMain && line.match(/^\s+--([a-z0-9_]+) \(/);
    if (flag) flags.push(flag[1]);
  }
  if (flags.length === 0) throw new Error(`no server/main.cpp flags in ${serverBinary} --helpfull`);
  return flags;
}

// environmentFlags returns kFlagNames from server/main.cpp: the flags that
// ApplyEnvironment reads as OGSKEL_<NAME>.
export function environmentFlags() {
  const source = readRepoFile("server/main.cpp");
  const list = source.match(/kFlagNames\[\]\s*=\s*\{([^}]*)\}/);
  if (!list) throw new Error("server/main.cpp: kFlagNames[] not found");
  return [...list[1].matchAll(/"([a-z0-9_]+)"/g)].map((m) => m[1]);
}

// serverEnvironmentNames: OGSKEL_<FLAG> for every flag that is both a real
// flag and read from the environment.
export function serverEnvironmentNames(serverBinary) {
  const flags = new Set(serverFlags(serverBinary));
  return new Set(environmentFlags().filter((f) => flags.has(f)).map((f) => "OGSKEL_" + f.toUpperCase()));
}

// checkEnvironmentParses runs `ogskel-server --version` with the given
// OGSKEL_* variables: main() parses every one of them (ApplyEnvironment) before
// --version exits, so a value of the wrong type fails here (exit 2).
export function checkEnvironmentParses(serverBinary, env) {
  const clean = Object.fromEntries(Object.entries(process.env).filter(([k]) => !k.startsWith("OGSKEL_")));
  const r = run(serverBinary, ["--version"], { env: { ...clean, ...env } });
  return { ok: r.status === 0, output: (r.stdout + r.stderr).trim() };
}

// Memory a replica needs for a given --memory-budget-bytes: a job holds about
// 40 bytes per point at the default K at its peak (bench/RESULTS.md), while the
// budget counts the 12 bytes per buffered point; plus the process itself.
export const PEAK_BYTES_PER_POINT = 40;
export const BUFFERED_BYTES_PER_POINT = 12;
export const PROCESS_BASE_BYTES = 128 * 1024 * 1024;
export function minimumMemoryBytes(budgetBytes) {
  return Math.ceil((budgetBytes * PEAK_BYTES_PER_POINT) / BUFFERED_BYTES_PER_POINT) + PROCESS_BASE_BYTES;
}
