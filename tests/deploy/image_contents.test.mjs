// What the runtime stage holds: the files it copies from the build stage exist
// after `cmake --install` of this build, and every shared library `ldd` finds
// for the executables it copies comes from a package the runtime stage installs (or
// one apt pulls in with it, or the base image's own C/C++ runtime).
import test from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { requireEnv, run, which } from "./lib/tools.mjs";
import { aptInstallPackages, instructionsOf, parseDockerfile } from "./lib/dockerfile.mjs";

const buildDir = requireEnv("OGSKEL_BUILD_DIR");
for (const tool of ["ldd", "dpkg", "dpkg-query", "cmake"]) {
  if (!which(tool)) {
    console.error(`image_contents: '${tool}' not found; this test needs a Debian machine (bash scripts/quickstart.sh setup)`);
    process.exit(1);
  }
}

// debian:12-slim's C and C++ runtime (libstdc++6 is there as a dependency of apt).
const BASE_IMAGE_PACKAGES = ["libc6", "libgcc-s1", "libstdc++6"];

const { stages } = parseDockerfile();
const [build, runtime] = [stages[0], stages.at(-1)];
const prefix = instructionsOf(build, "RUN").map((r) => r.args).join(" ")
  .match(/cmake --install build --prefix (\S+)/)?.[1];

const installDir = fs.mkdtempSync(path.join(os.tmpdir(), "ogskel-install-"));
process.on("exit", () => fs.rmSync(installDir, { recursive: true, force: true }));

test("cmake --install of this build succeeds", () => {
  assert.ok(prefix, "the build stage has no `cmake --install build --prefix P`");
  const r = run("cmake", ["--install", buildDir, "--prefix", installDir]);
  assert.equal(r.status, 0, `cmake --install failed: ${r.stderr}`);
});

// Files the runtime stage copies out of the install prefix, mapped into installDir.
function copiedFiles() {
  const files = [];
  for (const copy of instructionsOf(runtime, "COPY")) {
    for (const source of copy.words.slice(0, -1)) {
      assert.ok(source.startsWith(prefix + "/"), `COPY ${source} is outside the install prefix ${prefix}`);
      files.push(path.join(installDir, path.relative(prefix, source)));
    }
  }
  return files;
}

test("every file the runtime stage copies is installed", () => {
  const files = copiedFiles();
  assert.ok(files.length >= 2);
  for (const name of ["ogskel-server", "ogskel"]) {
    assert.ok(files.some((f) => path.basename(f) === name), `runtime stage does not copy ${name}`);
  }
  for (const f of files) assert.ok(fs.existsSync(f), `${path.relative(installDir, f)} is not installed by cmake --install`);
});

// owners maps library files to the Debian packages that ship them, with one
// `dpkg -S` call (each call reads the whole dpkg database). usrmerge means dpkg
// may know a file under /lib or /usr/lib, so each file is asked under both and
// under its real path.
function owners(files) {
  const aliases = new Map();  // path dpkg may know -> library file
  for (const file of files) {
    for (const p of [file, fs.realpathSync(file)]) {
      aliases.set(p, file);
      aliases.set(p.startsWith("/usr/") ? p.slice(4) : "/usr" + p, file);
    }
  }
  const r = run("dpkg", ["-S", ...aliases.keys()]);  // exits 1 when some alias is unknown
  const result = new Map();
  for (const line of r.stdout.split("\n")) {
    const m = line.match(/^([^:,\s]+)(?::[^:\s]+)?: (\S+)$/);
    if (m && aliases.has(m[2])) result.set(aliases.get(m[2]), m[1]);
  }
  return result;
}

// dependencyClosure: the packages apt installs for `packages` (Depends and
// Pre-Depends, recursively), read from this machine's dpkg database, where the
// runtime libraries are installed as dependencies of the -dev packages.
function dependencyClosure(packages) {
  const depends = new Map();
  const r = run("dpkg-query", ["-W", "-f", "${Package}\t${Depends}, ${Pre-Depends}\n"]);
  for (const line of r.stdout.split("\n")) {
    const [name, deps = ""] = line.split("\t");
    const names = deps.split(",").map((alt) => alt.split("|")[0].trim().split(/[\s:(]/)[0]).filter(Boolean);
    depends.set(name, [...(depends.get(name) || []), ...names]);
  }
  const seen = new Set();
  const todo = [...packages];
  while (todo.length > 0) {
    const p = todo.pop();
    if (seen.has(p)) continue;
    seen.add(p);
    todo.push(...(depends.get(p) || []));
  }
  return seen;
}

test("every shared library of the executables comes from a runtime package", () => {
  const runtimePackages = aptInstallPackages(runtime);
  const provided = dependencyClosure([...runtimePackages, ...BASE_IMAGE_PACKAGES]);
  const users = new Map();  // library file -> executables that load it
  for (const file of copiedFiles()) {
    const r = run("ldd", [file]);
    assert.equal(r.status, 0, `ldd ${file}: ${r.stderr}`);
    for (const line of r.stdout.split("\n")) {
      assert.ok(!/not found/.test(line), `${path.basename(file)}: ${line.trim()}`);
      const lib = line.match(/=>\s+(\/\S+)/)?.[1];
      if (!lib) continue;  // linux-vdso, the dynamic loader itself
      users.set(lib, [...(users.get(lib) || []), path.basename(file)]);
    }
  }
  const owner = owners([...users.keys()]);
  const needed = new Map();  // package -> libraries
  for (const [lib, by] of users) {
    const pkg = owner.get(lib);
    assert.ok(pkg, `${lib} (needed by ${by.join(", ")}) belongs to no Debian package`);
    if (!needed.has(pkg)) needed.set(pkg, new Set());
    needed.get(pkg).add(path.basename(lib));
  }
  const missing = [...needed.keys()].filter((p) => !provided.has(p));
  assert.deepEqual(missing, [], "packages the runtime stage must install (apt-get install in the Dockerfile): " +
    missing.map((p) => `${p} (${[...needed.get(p)].join(", ")})`).join("; "));
  console.log(`# runtime packages needed: ${[...needed.keys()].sort().join(" ")}`);
});

test("every package the runtime stage installs exists in Debian 12", () => {
  const packages = aptInstallPackages(runtime);
  const r = run("apt-cache", ["show", "--no-all-versions", ...packages]);
  const known = new Set([...r.stdout.matchAll(/^Package: (\S+)$/gm)].map((m) => m[1]));
  for (const p of packages) assert.ok(known.has(p), `apt-cache show ${p}: no such package (or no apt lists yet: apt-get update)`);
});
