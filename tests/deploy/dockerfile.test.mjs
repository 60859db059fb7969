// The Dockerfile: lint (dockerfile-utils, warnings fail too) and the properties
// the deployment relies on (multi-stage, the README's build, non-root numeric
// user, both ports, health check with real CLI flags, exec-form entrypoint).
import test from "node:test";
import assert from "node:assert/strict";
import { loadTool, readRepoFile, requireEnv, run } from "./lib/tools.mjs";
import { aptInstallPackages, execForm, instructionsOf, parseDockerfile } from "./lib/dockerfile.mjs";
import { checkEnvironmentParses, serverEnvironmentNames } from "./lib/server.mjs";

const { validate, ValidationSeverity } = await loadTool("dockerfile-utils");
const cli = requireEnv("OGSKEL_CLI");
const server = requireEnv("OGSKEL_SERVER");

// Every optional rule of dockerfile-utils raised to an error.
const strict = Object.fromEntries(
  ["deprecatedMaintainer", "directiveCasing", "emptyContinuationLine", "instructionCasing",
   "instructionCmdMultiple", "instructionEntrypointMultiple", "instructionHealthcheckMultiple",
   "instructionJSONInSingleQuotes", "instructionWorkdirRelative"].map((k) => [k, ValidationSeverity.ERROR]));

function lint(text) {
  return validate(text, strict).map((d) => `line ${d.range.start.line + 1}: ${d.message}`);
}

const { text, stages } = parseDockerfile();
const build = stages[0];
const runtime = stages.at(-1);

test("dockerfile-utils finds no error or warning", () => {
  assert.deepEqual(lint(text), []);
});

test("the linter is live: it flags a broken Dockerfile", () => {
  // Guards against a lint that passes because the API changed under us.
  assert.ok(lint("from debian:12\nEXPOSE notaport\nENTRYPOINT ['x']\nHEALTHCHECK CMD\n").length >= 3);
});

test("two stages: debian:12 builds, debian:12-slim runs", () => {
  assert.equal(stages.length, 2, "expected a build and a runtime stage");
  assert.equal(build.image, "debian:12");
  assert.equal(build.name, "build");
  assert.equal(runtime.image, "debian:12-slim");
});

test("the build stage runs the README's quickstart build and the CMake install", () => {
  const runs = instructionsOf(build, "RUN").map((r) => r.args).join(" && ");
  assert.match(runs, /(^|\s)bash scripts\/quickstart\.sh build(\s|$)/);
  assert.match(runs, /cmake --install build --prefix \/opt\/ogskel(\s|$)/);
  // The same entry point the README gives to users, and a real command of it.
  assert.match(readRepoFile("README.md"), /bash scripts\/quickstart\.sh /);
  assert.match(readRepoFile("scripts/quickstart.sh"), /^\s*build\)/m);
  // Every -D option passed through OGSKEL_CMAKE_ARGS is a declared option.
  const options = new Set([...readRepoFile("CMakeLists.txt").matchAll(/^option\((\w+)/gm)].map((m) => m[1]));
  const cmakeArgs = runs.match(/OGSKEL_CMAKE_ARGS="([^"]*)"/);
  assert.ok(cmakeArgs, "OGSKEL_CMAKE_ARGS not set on the quickstart build");
  for (const arg of cmakeArgs[1].split(/\s+/)) {
    const name = arg.match(/^-D(\w+)=/);
    assert.ok(name && options.has(name[1]), `${arg} is not an option() of CMakeLists.txt`);
  }
});

test("the runtime stage copies only from the build stage", () => {
  const copies = instructionsOf(runtime, "COPY");
  assert.ok(copies.length > 0);
  for (const c of copies) assert.equal(c.flags.from, "build", `line ${c.line}: COPY not --from=build`);
  assert.deepEqual(instructionsOf(runtime, "ADD"), []);
});

test("the runtime stage has ogskel-remote beside ogskel (the health check runs through it)", () => {
  // One COPY, so that both land in the same directory.
  const together = instructionsOf(runtime, "COPY").filter((c) => {
    const names = c.args.trim().split(/\s+/).slice(0, -1).map((path) => path.split("/").at(-1));
    return names.includes("ogskel") && names.includes("ogskel-remote");
  });
  assert.equal(together.length, 1);
});

test("the runtime user is numeric, not root, and created in the image", () => {
  const users = instructionsOf(runtime, "USER");
  assert.ok(users.length > 0, "runtime stage has no USER");
  const user = users.at(-1).args.trim();
  const m = user.match(/^(\d+)(?::(\d+))?$/);
  assert.ok(m, `USER ${user} is not numeric (Kubernetes runAsNonRoot needs a uid)`);
  assert.notEqual(Number(m[1]), 0);
  if (m[2] !== undefined) assert.notEqual(Number(m[2]), 0);
  const runs = instructionsOf(runtime, "RUN").map((r) => r.args).join(" ");
  assert.match(runs, new RegExp(`useradd [^&]*--uid ${m[1]}\\b`));
});

function envOf(stage) {
  const env = {};
  for (const e of instructionsOf(stage, "ENV")) {
    for (const word of e.words) {
      const [k, ...v] = word.split("=");
      env[k] = v.join("=").replace(/^"(.*)"$/, "$1");
    }
  }
  return env;
}

test("ports: EXPOSE 50051 and 9090, the ones OGSKEL_ADDRESS and OGSKEL_METRICS_ADDRESS listen on", () => {
  const exposed = instructionsOf(runtime, "EXPOSE").flatMap((e) => e.words);
  const env = envOf(runtime);
  assert.equal(env.OGSKEL_ADDRESS, "0.0.0.0:50051");
  assert.equal(env.OGSKEL_METRICS_ADDRESS, "0.0.0.0:9090");
  assert.deepEqual(exposed.sort(), ["50051", "9090"]);
});

test("ENV sets only real ogskel-server variables, with values it parses", () => {
  const env = envOf(runtime);
  const known = serverEnvironmentNames(server);
  for (const name of Object.keys(env)) assert.ok(known.has(name), `${name} is not an ogskel-server variable`);
  const parsed = checkEnvironmentParses(server, env);
  assert.ok(parsed.ok, parsed.output);
  assert.equal(env.OGSKEL_LOG_FORMAT, "json");
});

test("HEALTHCHECK runs `ogskel health` on the gRPC port with flags the CLI has", () => {
  const checks = instructionsOf(runtime, "HEALTHCHECK");
  assert.equal(checks.length, 1);
  const m = checks[0].args.match(/^CMD\s+(\[.*\])\s*$/s);
  assert.ok(m, "HEALTHCHECK is not CMD in exec form");
  const argv = execForm(m[1]);
  assert.ok(argv, "HEALTHCHECK CMD is not a JSON array");
  assert.deepEqual(argv.slice(0, 2), ["ogskel", "health"]);
  assert.equal(argv[argv.indexOf("--server") + 1], "127.0.0.1:50051");
  const help = run(cli, ["health", "--help"]).stdout;
  for (const flag of argv.filter((a) => a.startsWith("--"))) {
    assert.ok(help.includes(`  ${flag} `), `ogskel health has no ${flag}`);
  }
  // Its own timeout stays below Docker's, so a hung check reports the CLI's error.
  const own = Number(argv[argv.indexOf("--timeout") + 1]);
  assert.ok(own > 0 && own < parseFloat(checks[0].flags.timeout), "ogskel --timeout must be below --timeout=");
});

test("ENTRYPOINT is ogskel-server in exec form, STOPSIGNAL SIGTERM", () => {
  const entry = instructionsOf(runtime, "ENTRYPOINT");
  assert.equal(entry.length, 1);
  assert.deepEqual(execForm(entry[0].args), ["ogskel-server"], "exec form keeps the server PID 1, so it gets SIGTERM");
  assert.deepEqual(instructionsOf(runtime, "STOPSIGNAL").map((s) => s.args.trim()), ["SIGTERM"]);
  // The drain relies on sigwait() of blocked signals, which PID 1 receives too.
  const main = readRepoFile("server/main.cpp");
  assert.match(main, /sigaddset\(&signals, SIGTERM\)/);
  assert.match(main, /pthread_sigmask\(SIG_BLOCK/);
  assert.match(main, /sigwait\(/);
});

test("OCI labels and runtime packages from apt without recommends", () => {
  const labels = instructionsOf(runtime, "LABEL").flatMap((l) => l.words).join(" ");
  for (const key of ["title", "description", "version"]) {
    assert.match(labels, new RegExp(`org\\.opencontainers\\.image\\.${key}=`));
  }
  assert.ok(aptInstallPackages(runtime).length > 0);
  assert.match(instructionsOf(runtime, "RUN").map((r) => r.args).join(" "), /--no-install-recommends/);
  assert.match(instructionsOf(runtime, "RUN").map((r) => r.args).join(" "), /rm -rf \/var\/lib\/apt\/lists/);
});

test(".dockerignore keeps build trees, git and node_modules out of the context", () => {
  const ignore = readRepoFile(".dockerignore").split("\n").map((l) => l.trim());
  for (const entry of [".git", "build*/", "out/", "**/node_modules"]) {
    assert.ok(ignore.includes(entry), `.dockerignore lacks ${entry}`);
  }
});
