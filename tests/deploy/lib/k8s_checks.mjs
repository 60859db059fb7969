// The checks both Kubernetes tests run on a kustomization's objects (rendered
// by kubectl or assembled from the files): schema validity and what the
// deployment relies on (probes, drain vs grace period, security context,
// Services, HPA, PDB, real OGSKEL_* settings, resources for the budget).
import test from "node:test";
import assert from "node:assert/strict";
import { readRepoFile, requireEnv, run } from "./tools.mjs";
import { instructionsOf, parseDockerfile } from "./dockerfile.mjs";
import { modelErrors } from "./k8s.mjs";
import { checkEnvironmentParses, minimumMemoryBytes, serverEnvironmentNames } from "./server.mjs";

const cli = requireEnv("OGSKEL_CLI");
const server = requireEnv("OGSKEL_SERVER");

const GRPC_PORT = 50051;
const METRICS_PORT = 9090;
const SERVICE_NAME = "ogskel.v1.Skeletonizer";

// quantity turns a Kubernetes quantity ("500m", "2", "1536Mi", "1G") into a number.
export function quantity(q) {
  const m = String(q).match(/^(\d+(?:\.\d+)?)(m|k|M|G|T|Ki|Mi|Gi|Ti)?$/);
  assert.ok(m, `cannot read quantity ${q}`);
  const factor = { m: 1e-3, k: 1e3, M: 1e6, G: 1e9, T: 1e12, Ki: 2 ** 10, Mi: 2 ** 20, Gi: 2 ** 30, Ti: 2 ** 40 };
  return Number(m[1]) * (m[2] ? factor[m[2]] : 1);
}

function only(objects, kind, predicate = () => true) {
  const found = objects.filter((o) => o.kind === kind && predicate(o));
  assert.equal(found.length, 1, `expected one ${kind}, found ${found.length}`);
  return found[0];
}

function selects(selector, labels) {
  return Object.entries(selector ?? {}).every(([k, v]) => labels?.[k] === v) && Object.keys(selector ?? {}).length > 0;
}

// parts returns the pieces of a kustomization the checks look at.
function parts(objects) {
  const deployment = only(objects, "Deployment");
  const pod = deployment.spec.template;
  const container = pod.spec.containers[0];
  const configName = container.envFrom?.find((e) => e.configMapRef)?.configMapRef.name;
  const config = only(objects, "ConfigMap", (o) => o.metadata.name === configName);
  return { deployment, pod, container, config: config.data };
}

function probeArgv(probe) {
  return probe?.exec?.command ?? null;
}

// overlayKind says what a kustomization of KUSTOMIZATIONS is: with TLS (and
// the token), and exposed outside the cluster.
export function overlayKind(name) {
  return { tls: name !== "base", external: name === "overlays/external" };
}

// seconds reads a duration setting of the ConfigMap (a number of seconds),
// or the server's own default when the ConfigMap leaves it out.
function seconds(config, name) {
  if (config[name] !== undefined) return Number(config[name]);
  const help = run(server, ["--helpfull"]);
  const flag = name.replace(/^OGSKEL_/, "").toLowerCase();
  const m = (help.stdout + help.stderr).match(new RegExp(`--${flag} \\(.*?\\); default: ([0-9.]+)`, "s"));
  assert.ok(m, `no default for --${flag} in ogskel-server --helpfull`);
  return Number(m[1]);
}

// defineChecks registers the tests for one kustomization; objectsOf() is called
// once, inside the first test, so a failure to render is a test failure.
export function defineChecks(label, objectsOf, { tls, external = false }) {
  let cached;
  const objects = () => (cached ??= objectsOf());

  test(`${label}: renders`, () => {
    assert.ok(objects().length > 0);
  });

  test(`${label}: every object validates against its Kubernetes schema`, async () => {
    const errors = [];
    for (const o of objects()) {
      const e = await modelErrors(o);
      if (e) errors.push(e);
    }
    assert.deepEqual(errors, []);
    const kinds = objects().map((o) => o.kind).sort();
    const expected = ["ConfigMap", "Deployment", "HorizontalPodAutoscaler", "PodDisruptionBudget", "Service", "Service"];
    if (tls) expected.push("Secret", "Secret");
    if (external) expected.push("Service");
    assert.deepEqual(kinds, expected.sort());
  });

  test(`${label}: every object carries the app.kubernetes.io labels`, () => {
    for (const o of objects()) {
      assert.equal(o.metadata.labels?.["app.kubernetes.io/name"], "ogskel", `${o.kind}/${o.metadata.name}`);
      assert.equal(o.metadata.labels?.["app.kubernetes.io/part-of"], "ogskel", `${o.kind}/${o.metadata.name}`);
    }
  });

  test(`${label}: the Deployment selects its own pods and runs the project's image`, () => {
    const { deployment, pod, container } = parts(objects());
    assert.ok(selects(deployment.spec.selector.matchLabels, pod.metadata.labels));
    const version = readRepoFile("CMakeLists.txt").match(/project\(ogskel VERSION (\S+)/)[1];
    assert.equal(container.image, `ogskel:${version}`);
  });

  test(`${label}: ports named grpc and metrics, scraped by Prometheus on the metrics port`, () => {
    const { pod, container, config } = parts(objects());
    const ports = Object.fromEntries(container.ports.map((p) => [p.name, p.containerPort]));
    assert.deepEqual(ports, { grpc: GRPC_PORT, metrics: METRICS_PORT });
    assert.equal(config.OGSKEL_ADDRESS, `0.0.0.0:${GRPC_PORT}`);
    assert.equal(config.OGSKEL_METRICS_ADDRESS, `0.0.0.0:${METRICS_PORT}`);
    const a = pod.metadata.annotations;
    assert.equal(a["prometheus.io/scrape"], "true");
    assert.equal(a["prometheus.io/port"], String(METRICS_PORT));
    assert.equal(a["prometheus.io/path"], "/metrics");
  });

  test(`${label}: probes ask the gRPC port for health`, () => {
    const { container } = parts(objects());
    for (const name of ["startupProbe", "readinessProbe", "livenessProbe"]) {
      const probe = container[name];
      assert.ok(probe, `no ${name}`);
      const handlers = ["grpc", "exec", "httpGet", "tcpSocket"].filter((h) => probe[h]);
      assert.equal(handlers.length, 1, `${name} has handlers ${handlers}`);
      if (!tls) {
        assert.equal(probe.grpc?.port, GRPC_PORT, `${name} is not a gRPC probe of port ${GRPC_PORT}`);
      } else {
        // The kubelet's gRPC probes speak plaintext: with TLS on they must be
        // `ogskel health` over TLS, verified with the mounted CA.
        const argv = probeArgv(probe);
        assert.ok(argv, `${name} must be an exec probe with TLS`);
        assert.deepEqual(argv.slice(0, 2), ["ogskel", "health"]);
        assert.equal(argv[argv.indexOf("--server") + 1], `127.0.0.1:${GRPC_PORT}`);
        assert.ok(argv.includes("--tls-ca"), `${name} lacks --tls-ca`);
        const own = Number(argv[argv.indexOf("--timeout") + 1]);
        assert.ok(own > 0 && own < probe.timeoutSeconds, `${name}: ogskel --timeout must be below timeoutSeconds`);
      }
    }
    if (!tls) {
      assert.equal(container.readinessProbe.grpc.service, SERVICE_NAME);
      assert.ok(!container.livenessProbe.grpc.service, "liveness asks the whole server (service \"\")");
      // The server registers exactly that name with the health service.
      assert.match(readRepoFile("server/src/server.cpp"), new RegExp(`SetServingStatus\\("${SERVICE_NAME}"`));
    }
  });

  test(`${label}: probe and health-check flags exist in the CLI`, () => {
    const help = run(cli, ["health", "--help"]).stdout;
    // The plaintext health command the TLS probes extend.
    for (const flag of ["--server", "--timeout"]) assert.ok(help.includes(`  ${flag} `), `ogskel health has no ${flag}`);
    // Every flag an exec probe passes (--tls-ca, --tls-cert, ... with TLS).
    const { container } = parts(objects());
    for (const name of ["startupProbe", "readinessProbe", "livenessProbe"]) {
      for (const arg of probeArgv(container[name]) ?? []) {
        if (arg.startsWith("--")) assert.ok(help.includes(`  ${arg} `), `${name}: ogskel health has no ${arg}`);
      }
    }
  });

  test(`${label}: a preStop delay, then the drain, within terminationGracePeriodSeconds`, () => {
    const { pod, container, config } = parts(objects());
    const drain = Number(config.OGSKEL_DRAIN_SECONDS);
    assert.ok(drain > 0, "set OGSKEL_DRAIN_SECONDS in the ConfigMap");
    // While the endpoints update, the pod keeps serving: without the delay
    // SIGTERM comes at once and clients still sent there get UNAVAILABLE.
    const preStop = container.lifecycle?.preStop?.exec?.command;
    assert.ok(preStop, "no preStop exec hook");
    assert.equal(preStop[0], "sleep", `preStop is ${preStop}`);
    const delay = Number(preStop[1]);
    assert.ok(delay >= 2 && delay <= 15, `preStop sleeps ${preStop[1]} s`);
    assert.ok(pod.spec.terminationGracePeriodSeconds > delay + drain,
              `terminationGracePeriodSeconds ${pod.spec.terminationGracePeriodSeconds} <= ${delay} + ${drain}`);
  });

  test(`${label}: connections age out, so clients reach pods added later`, () => {
    const { config } = parts(objects());
    const age = seconds(config, "OGSKEL_MAX_CONNECTION_AGE");
    const grace = seconds(config, "OGSKEL_MAX_CONNECTION_AGE_GRACE");
    assert.ok(age > 0 && age <= 3600, `--max-connection-age ${age} s: long-lived clients never rebalance`);
    assert.ok(grace > 0, "--max-connection-age-grace 0 would cut calls in flight");
    assert.ok(seconds(config, "OGSKEL_UPLOAD_IDLE_TIMEOUT") > 0, "stalled uploads must end");
  });

  test(`${label}: non-root, read-only, no privileges, RuntimeDefault seccomp`, () => {
    const { pod, container } = parts(objects());
    const podSc = pod.spec.securityContext;
    const sc = container.securityContext;
    assert.equal(podSc.runAsNonRoot, true);
    const imageUser = instructionsOf(parseDockerfile().stages.at(-1), "USER").at(-1).args.trim();
    assert.equal(`${podSc.runAsUser}:${podSc.runAsGroup}`, imageUser, "pod user differs from the image's USER");
    assert.equal(sc.readOnlyRootFilesystem, true);
    assert.equal(sc.allowPrivilegeEscalation, false);
    assert.deepEqual(sc.capabilities.drop, ["ALL"]);
    assert.equal((sc.seccompProfile ?? podSc.seccompProfile)?.type, "RuntimeDefault");
    assert.notEqual(sc.privileged, true);
    assert.equal(pod.spec.automountServiceAccountToken, false);
  });

  test(`${label}: ClusterIP and headless Services select the pods' gRPC port`, () => {
    const { pod } = parts(objects());
    const services = objects().filter((o) => o.kind === "Service");
    const headless = services.filter((s) => s.spec.clusterIP === "None");
    const clusterIP = services.filter((s) => s.spec.clusterIP !== "None" && (s.spec.type ?? "ClusterIP") === "ClusterIP");
    assert.equal(headless.length, 1, "one headless Service (clusterIP: None)");
    assert.equal(clusterIP.length, 1, "one ClusterIP Service");
    assert.equal(headless[0].metadata.name, "ogskel-headless");
    for (const s of services) {
      assert.ok(selects(s.spec.selector, pod.metadata.labels), `${s.metadata.name} selects no pod`);
      const grpc = s.spec.ports.find((p) => p.name === "grpc");
      assert.ok(grpc, `${s.metadata.name} has no grpc port`);
      assert.equal(grpc.port, GRPC_PORT);
      assert.ok(grpc.targetPort === "grpc" || grpc.targetPort === GRPC_PORT);
      assert.equal(grpc.appProtocol, "grpc");
    }
    assert.ok(clusterIP[0].spec.ports.some((p) => p.name === "metrics" && p.port === METRICS_PORT));
  });

  test(`${label}: /metrics (plain HTTP, no token) stays inside the cluster`, () => {
    for (const s of objects().filter((o) => o.kind === "Service")) {
      const type = s.spec.type ?? "ClusterIP";
      if (type === "ClusterIP") continue;
      assert.deepEqual(s.spec.ports.map((p) => p.name), ["grpc"], `${s.metadata.name} (${type}) exposes more than gRPC`);
    }
  });

  test(`${label}: the HPA scales the Deployment on CPU, and the PDB covers its pods`, () => {
    const { deployment, pod } = parts(objects());
    const hpa = only(objects(), "HorizontalPodAutoscaler");
    assert.equal(hpa.apiVersion, "autoscaling/v2");
    assert.deepEqual(hpa.spec.scaleTargetRef, { apiVersion: "apps/v1", kind: "Deployment", name: deployment.metadata.name });
    assert.ok(hpa.spec.metrics.some((m) => m.type === "Resource" && m.resource.name === "cpu"));
    const pdb = only(objects(), "PodDisruptionBudget");
    assert.ok(selects(pdb.spec.selector.matchLabels, pod.metadata.labels), "PDB selects no pod");
    assert.equal(pdb.spec.minAvailable, 1);
    // Else the PDB would block every voluntary eviction.
    assert.ok(hpa.spec.minReplicas > pdb.spec.minAvailable);
    // The HPA owns the scale: a replicas field would reset it on each apply.
    assert.equal(deployment.spec.replicas, undefined, "the Deployment sets replicas while an HPA scales it");
    // CPU utilization is measured against the request: there must be one.
    assert.ok(pod.spec.containers[0].resources.requests.cpu);
  });

  test(`${label}: the ConfigMap sets only real ogskel-server variables, with values it parses`, () => {
    const { config } = parts(objects());
    const known = serverEnvironmentNames(server);
    for (const name of Object.keys(config)) assert.ok(known.has(name), `${name} is not an ogskel-server variable`);
    const parsed = checkEnvironmentParses(server, config);
    assert.ok(parsed.ok, parsed.output);
  });

  test(`${label}: resources fit the memory budget and the workers`, () => {
    const { container, config } = parts(objects());
    const { requests, limits } = container.resources;
    const budget = Number(config.OGSKEL_MEMORY_BUDGET_BYTES);
    const workers = Number(config.OGSKEL_WORKERS);
    assert.ok(budget > 0 && workers > 0, "set OGSKEL_MEMORY_BUDGET_BYTES and OGSKEL_WORKERS (0 = every core of the node)");
    assert.ok(quantity(limits.memory) >= minimumMemoryBytes(budget),
              `memory limit ${limits.memory} < ${minimumMemoryBytes(budget)} bytes needed for budget ${budget}`);
    assert.ok(quantity(requests.memory) >= budget, "memory request below the budget");
    assert.equal(quantity(limits.cpu), workers, "CPU limit = OGSKEL_WORKERS");
    assert.ok(quantity(requests.cpu) <= quantity(limits.cpu) && quantity(requests.memory) <= quantity(limits.memory));
  });

  if (tls) {
    test(`${label}: TLS and token files come from mounted Secrets, read-only, not world-readable`, () => {
      const all = objects();
      const { pod, container, config } = parts(all);
      const mounted = new Map();  // file path in the container -> [secret, key]
      for (const m of container.volumeMounts ?? []) {
        const volume = pod.spec.volumes.find((v) => v.name === m.name);
        assert.ok(volume?.secret, `volume ${m.name} is not a Secret`);
        assert.equal(m.readOnly, true, `${m.mountPath} is writable`);
        assert.equal(volume.secret.defaultMode, 0o440, `${m.name}: secret files must be 0440`);
        const secret = only(all, "Secret", (s) => s.metadata.name === volume.secret.secretName);
        for (const key of Object.keys(secret.data ?? {})) mounted.set(`${m.mountPath}/${key}`, [secret, key]);
      }
      for (const name of ["OGSKEL_TLS_CERT", "OGSKEL_TLS_KEY", "OGSKEL_AUTH_TOKEN_FILE"]) {
        assert.ok(mounted.has(config[name]), `${name}=${config[name]} is no mounted Secret file`);
      }
      if (config.OGSKEL_TLS_CLIENT_CA) assert.ok(mounted.has(config.OGSKEL_TLS_CLIENT_CA));
      for (const name of ["startupProbe", "readinessProbe", "livenessProbe"]) {
        const argv = probeArgv(container[name]);
        for (const flag of ["--tls-ca", "--tls-cert", "--tls-key"]) {
          if (argv.includes(flag)) assert.ok(mounted.has(argv[argv.indexOf(flag) + 1]), `${name} ${flag}: no such file`);
        }
        if (config.OGSKEL_TLS_CLIENT_CA) assert.ok(argv.includes("--tls-cert"), `${name}: mutual TLS needs --tls-cert`);
      }
      const [tlsSecret] = mounted.get(config.OGSKEL_TLS_CERT);
      assert.equal(tlsSecret.type, "kubernetes.io/tls");
      const token = Buffer.from(mounted.get(config.OGSKEL_AUTH_TOKEN_FILE)[0].data.token, "base64").toString();
      assert.match(token, /^[0-9a-f]{64}$/, "make-secrets.sh's token: 32 random bytes in hex");
    });
  }

  if (external) {
    test(`${label}: a LoadBalancer Service for clients outside, to the gRPC port, with TLS on`, () => {
      const { pod, config } = parts(objects());
      const lb = only(objects(), "Service", (o) => o.spec.type === "LoadBalancer");
      assert.ok(selects(lb.spec.selector, pod.metadata.labels), "the LoadBalancer selects no pod");
      assert.deepEqual(lb.spec.ports.map((p) => [p.name, p.port, p.targetPort]), [["grpc", GRPC_PORT, "grpc"]]);
      assert.equal(lb.spec.externalTrafficPolicy, "Local", "keep the clients' addresses (per-peer limit)");
      assert.ok(config.OGSKEL_TLS_CERT && config.OGSKEL_AUTH_TOKEN_FILE, "exposed without TLS and the token");
    });
  }
}
