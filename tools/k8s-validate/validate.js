#!/usr/bin/env node
// Validates rendered Kustomize output for deploy/ (called by scripts/validate-deploy.sh).
//
//   node validate.js check NAME=RENDERED.yaml ...      schema + graspd's own rules, per overlay
//   node validate.js selftest RENDERED-PROD.yaml       each rule fires on a mutated copy
//   node validate.js smoke RENDERED.yaml OUT.yaml PORT NAME
//                                                      the graspd Deployment as NAME, runnable by
//                                                      `podman kube play` on 127.0.0.1:PORT;
//                                                      prints the container's command
//
// `check` validates every object against the Kubernetes JSON schemas of kubernetes-models
// (pinned in package.json), then the rules below that the schemas cannot express. Every
// failure names the overlay, the object (Kind/namespace/name) and what is wrong; the exit
// status is 1 if anything failed. An overlay named "prod" (or "prod-*") gets the production
// rules too. The schemas do not reject unknown fields, so the rules read every field they
// rely on: a misspelt one shows up as missing.
"use strict";

const fs = require("fs");
const yaml = require("js-yaml");

// apiVersion -> module of kubernetes-models that exports its kinds.
const MODULES = {
  v1: "kubernetes-models/v1",
  "apps/v1": "kubernetes-models/apps/v1",
  "autoscaling/v2": "kubernetes-models/autoscaling/v2",
  "policy/v1": "kubernetes-models/policy/v1",
  "networking.k8s.io/v1": "kubernetes-models/networking.k8s.io/v1",
};

const GRPC_HEALTH_SERVICE = "graspd.v1.GraspPlanner";
// Peak RSS per face of a hierarchy build: 520 MB for 1,111,216 faces (bench/README.md).
const BUILD_BYTES_PER_FACE = 470;
const BASELINE_BYTES = 64 * 2 ** 20;
const UPLOADS_IN_FLIGHT = 2;

function loadDocs(file) {
  return yaml.loadAll(fs.readFileSync(file, "utf8")).filter((d) => d != null);
}

function id(obj) {
  const ns = obj.metadata && obj.metadata.namespace ? `${obj.metadata.namespace}/` : "";
  return `${obj.kind}/${ns}${obj.metadata ? obj.metadata.name : "?"}`;
}

// Kubernetes quantity -> number (bytes for memory, cores for cpu).
function quantity(q) {
  if (q === undefined || q === null) return undefined;
  const m = /^([0-9.]+)([a-zA-Z]*)$/.exec(String(q));
  if (!m) return NaN;
  const units = {
    "": 1, m: 1e-3, k: 1e3, M: 1e6, G: 1e9, T: 1e12,
    Ki: 2 ** 10, Mi: 2 ** 20, Gi: 2 ** 30, Ti: 2 ** 40,
  };
  return units[m[2]] === undefined ? NaN : Number(m[1]) * units[m[2]];
}

// Redis sizes ("768mb", "3gb": redis' units are powers of 1024 for kb/mb/gb).
function redisBytes(s) {
  const m = /^([0-9]+)(b|kb|mb|gb)?$/i.exec(String(s));
  if (!m) return NaN;
  const mult = { b: 1, kb: 1024, mb: 1024 ** 2, gb: 1024 ** 3 }[(m[2] || "b").toLowerCase()];
  return Number(m[1]) * mult;
}

function matches(selector, labels) {
  if (!selector || Object.keys(selector).length === 0) return false;
  return Object.entries(selector).every(([k, v]) => labels && labels[k] === v);
}

function validateSchema(obj) {
  const mod = MODULES[obj.apiVersion];
  if (!mod) return [`no schema for apiVersion ${obj.apiVersion} (add it to MODULES if intended)`];
  const Kind = require(mod)[obj.kind];
  if (!Kind) return [`no schema for ${obj.apiVersion} ${obj.kind}`];
  try {
    new Kind(obj).validate();
    return [];
  } catch (e) {
    const details = e.errors || e.details;
    if (Array.isArray(details) && details.length > 0) {
      return details.map((d) => `schema: ${d.instancePath || "/"} ${d.message}` +
        (d.params && Object.keys(d.params).length ? ` ${JSON.stringify(d.params)}` : ""));
    }
    return [`schema: ${e.message}`];
  }
}

// The container's environment as the kubelet builds it for $(VAR) expansion: envFrom
// ConfigMaps, then env (values and configMapKeyRef). Unresolvable references are reported.
function containerEnv(container, configMaps, errors) {
  const env = {};
  for (const src of container.envFrom || []) {
    if (src.configMapRef) {
      const cm = configMaps[src.configMapRef.name];
      if (!cm) errors.push(`container ${container.name}: envFrom ConfigMap ${src.configMapRef.name} is not in the rendered output`);
      else Object.assign(env, cm.data || {});
    }
  }
  for (const e of container.env || []) {
    if (e.value !== undefined) env[e.name] = e.value;
    else if (e.valueFrom && e.valueFrom.configMapKeyRef) {
      const ref = e.valueFrom.configMapKeyRef;
      const cm = configMaps[ref.name];
      if (!cm || !cm.data || !(ref.key in cm.data)) {
        errors.push(`container ${container.name}: env ${e.name} refers to ConfigMap ${ref.name} key ${ref.key}, which is not rendered`);
      } else env[e.name] = cm.data[ref.key];
    }
  }
  return env;
}

function expand(arg, env, container, errors) {
  return String(arg).replace(/\$\(([A-Za-z_][A-Za-z0-9_]*)\)/g, (all, name) => {
    if (name in env) return env[name];
    errors.push(`container ${container.name}: argument "${arg}" uses $(${name}), which no env/envFrom defines (the kubelet would pass it literally)`);
    return all;
  });
}

// --name=value or --name value from expanded args.
function flagsOf(args) {
  const flags = {};
  for (let i = 0; i < args.length; ++i) {
    const m = /^--?([A-Za-z0-9_-]+)(?:=(.*))?$/.exec(args[i]);
    if (!m) continue;
    if (m[2] !== undefined) flags[m[1]] = m[2];
    else if (i + 1 < args.length && !String(args[i + 1]).startsWith("-")) flags[m[1]] = args[++i];
    else flags[m[1]] = "true";
  }
  return flags;
}

function checkContainerBasics(where, podSpec, c, push) {
  const r = c.resources || {};
  for (const res of ["cpu", "memory"]) {
    if (!r.requests || r.requests[res] === undefined) push(`${where}: container ${c.name} has no resources.requests.${res}`);
  }
  if (!r.limits || r.limits.memory === undefined) push(`${where}: container ${c.name} has no resources.limits.memory`);
  if (r.requests && r.limits) {
    for (const res of ["cpu", "memory"]) {
      const req = quantity(r.requests[res]);
      const lim = quantity(r.limits[res]);
      if (Number.isNaN(req) || Number.isNaN(lim)) push(`${where}: container ${c.name} has an unreadable ${res} quantity`);
      else if (req !== undefined && lim !== undefined && req > lim) push(`${where}: container ${c.name} requests more ${res} than its limit`);
    }
  }
  const sc = c.securityContext || {};
  const psc = podSpec.securityContext || {};
  if (!(sc.runAsNonRoot === true || (psc.runAsNonRoot === true && sc.runAsNonRoot !== false))) push(`${where}: container ${c.name} is not runAsNonRoot`);
  if (sc.readOnlyRootFilesystem !== true) push(`${where}: container ${c.name} lacks readOnlyRootFilesystem: true`);
  if (sc.allowPrivilegeEscalation !== false) push(`${where}: container ${c.name} lacks allowPrivilegeEscalation: false`);
  if (sc.privileged === true) push(`${where}: container ${c.name} is privileged`);
  const drop = (sc.capabilities && sc.capabilities.drop) || [];
  if (!drop.includes("ALL")) push(`${where}: container ${c.name} does not drop ALL capabilities`);
  if (sc.capabilities && sc.capabilities.add && sc.capabilities.add.length) push(`${where}: container ${c.name} adds capabilities ${sc.capabilities.add}`);
  if (!c.readinessProbe) push(`${where}: container ${c.name} has no readinessProbe`);
  if (!c.livenessProbe) push(`${where}: container ${c.name} has no livenessProbe`);
}

// The rules for the graspd container: probes on the gRPC port, flags that fit the resources,
// a termination grace period longer than the drain.
function checkGraspd(where, podSpec, c, configMaps, push, prod, podAnnotations) {
  const errors = [];
  const env = containerEnv(c, configMaps, errors);
  const args = [...(c.command || []).slice(1), ...(c.args || [])].map((a) => expand(a, env, c, errors));
  errors.forEach((e) => push(`${where}: ${e}`));
  const flags = flagsOf(args);

  const grpcPort = (c.ports || []).find((p) => p.name === "grpc");
  if (!grpcPort) return push(`${where}: container graspd has no port named grpc`);
  const address = flags.address;
  if (!address) push(`${where}: graspd has no --address (its default, 127.0.0.1, is unreachable from outside the pod)`);
  else {
    const m = /^(.*):([0-9]+)$/.exec(address);
    if (!m || Number(m[2]) !== grpcPort.containerPort) push(`${where}: --address=${address} does not listen on containerPort ${grpcPort.containerPort}`);
    else if (m[1] === "127.0.0.1" || m[1] === "localhost" || m[1] === "[::1]") push(`${where}: --address=${address} listens on loopback only`);
  }
  // Metrics: --metrics_address listens on the port named metrics, off loopback, and the
  // prometheus.io annotations of the pod point at it.
  if (flags.metrics_address) {
    const metricsPort = (c.ports || []).find((p) => p.name === "metrics");
    const m = /^(.*):([0-9]+)$/.exec(flags.metrics_address);
    const annotations = podAnnotations || {};
    if (!metricsPort) push(`${where}: graspd has --metrics_address but no port named metrics`);
    else if (!m || Number(m[2]) !== metricsPort.containerPort) push(`${where}: --metrics_address=${flags.metrics_address} does not listen on containerPort ${metricsPort.containerPort}`);
    else if (m[1] === "127.0.0.1" || m[1] === "localhost" || m[1] === "[::1]") push(`${where}: --metrics_address=${flags.metrics_address} listens on loopback only`);
    else if (annotations["prometheus.io/scrape"] !== "true" || annotations["prometheus.io/port"] !== String(metricsPort.containerPort) || annotations["prometheus.io/path"] !== "/metrics") {
      push(`${where}: the pod's prometheus.io/scrape, port, path annotations must be "true", "${metricsPort.containerPort}", "/metrics" (got ${JSON.stringify(annotations)})`);
    }
  }
  for (const kind of ["startupProbe", "readinessProbe", "livenessProbe"]) {
    const probe = c[kind];
    if (!probe) {
      if (kind !== "startupProbe") push(`${where}: graspd has no ${kind}`);
      continue;
    }
    if (!probe.grpc) push(`${where}: graspd ${kind} is not a native gRPC probe (grpc: {port: ${grpcPort.containerPort}})`);
    else if (probe.grpc.port !== grpcPort.containerPort) push(`${where}: graspd ${kind} probes port ${probe.grpc.port}, the gRPC port is ${grpcPort.containerPort}`);
  }
  if (c.readinessProbe && c.readinessProbe.grpc && c.readinessProbe.grpc.service !== GRPC_HEALTH_SERVICE) {
    push(`${where}: graspd readinessProbe should ask for service ${GRPC_HEALTH_SERVICE} (got ${JSON.stringify(c.readinessProbe.grpc.service)})`);
  }

  // Termination: preStop sleep + --grace_seconds must fit in the grace period.
  const grace = Number(flags.grace_seconds !== undefined ? flags.grace_seconds : 10);
  const preStop = c.lifecycle && c.lifecycle.preStop && c.lifecycle.preStop.sleep ? Number(c.lifecycle.preStop.sleep.seconds) : 0;
  const period = podSpec.terminationGracePeriodSeconds === undefined ? 30 : podSpec.terminationGracePeriodSeconds;
  if (!Number.isFinite(grace)) push(`${where}: --grace_seconds=${flags.grace_seconds} is not a number`);
  else if (!(period > preStop + grace)) push(`${where}: terminationGracePeriodSeconds ${period} must exceed preStop ${preStop} s + --grace_seconds ${grace} s (the kubelet would SIGKILL a draining server)`);

  // CPU: --workers must be given (the default is the node's cores), within the limit.
  const workers = Number(flags.workers);
  const res = c.resources || {};
  if (!flags.workers || !Number.isInteger(workers) || workers < 1) push(`${where}: graspd needs an explicit --workers (got ${flags.workers}); its default is the node's core count`);
  else {
    const cpuReq = quantity(res.requests && res.requests.cpu);
    const cpuLim = quantity(res.limits && res.limits.cpu);
    if (cpuLim !== undefined && !(cpuLim > workers)) push(`${where}: limits.cpu ${res.limits.cpu} leaves no headroom above --workers=${workers} (gRPC threads and health probes would be throttled)`);
    if (cpuReq !== undefined && workers > Math.ceil(cpuReq)) push(`${where}: --workers=${workers} exceeds requests.cpu ${res.requests.cpu}`);
  }

  // Memory: both LRUs full + one max_faces build per worker + uploads + baseline.
  const num = (name) => Number(flags[name]);
  const needed = num("cache_bytes") + num("mesh_bytes") + workers * num("max_faces") * BUILD_BYTES_PER_FACE +
    UPLOADS_IN_FLIGHT * num("max_upload_bytes") + BASELINE_BYTES;
  const memLimit = quantity(res.limits && res.limits.memory);
  for (const name of ["cache_bytes", "mesh_bytes", "max_faces", "max_upload_bytes"]) {
    if (flags[name] === undefined) push(`${where}: graspd has no explicit --${name} (needed to size its memory limit)`);
  }
  if (Number.isFinite(needed) && memLimit !== undefined && needed > memLimit) {
    push(`${where}: limits.memory ${res.limits.memory} < ${(needed / 2 ** 20).toFixed(0)} MiB needed by the flags ` +
      `(cache_bytes + mesh_bytes + workers x max_faces x ${BUILD_BYTES_PER_FACE} B + ${UPLOADS_IN_FLIGHT} x max_upload_bytes + 64 MiB)`);
  }
  if (flags.redis === undefined || flags.redis === "") push(`${where}: graspd has no --redis (meshes would not be shared between replicas)`);

  const image = String(c.image || "");
  if (prod && (/:(dev|latest)$/.test(image) || !/:[^/]+$/.test(image) || image.startsWith("localhost/"))) {
    push(`${where}: prod image ${image} must be a released tag from a registry (not localhost/, :dev or :latest)`);
  }
  return { flags, workers, neededMiB: needed / 2 ** 20, limit: res.limits && res.limits.memory };
}

function check(name, file) {
  const prod = /^prod(\b|-)/.test(name);
  const failures = [];
  let docs;
  try {
    docs = loadDocs(file);
  } catch (e) {
    return [`${name}: cannot parse ${file}: ${e.message}`];
  }
  const push = (msg) => failures.push(`${name}: ${msg}`);

  for (const obj of docs) {
    for (const err of validateSchema(obj)) push(`${id(obj)}: ${err}`);
  }

  const byKind = (k) => docs.filter((d) => d.kind === k);
  const configMaps = Object.fromEntries(byKind("ConfigMap").map((c) => [c.metadata.name, c]));
  const deployments = byKind("Deployment");
  const graspd = deployments.find((d) => d.metadata.name === "graspd");
  if (!graspd) push("no Deployment graspd");
  const redis = deployments.find((d) => d.metadata.name === "graspd-redis");
  if (!redis) push("no Deployment graspd-redis");

  // Every object gets the common labels.
  for (const obj of docs) {
    const labels = (obj.metadata && obj.metadata.labels) || {};
    if (labels["app.kubernetes.io/part-of"] !== "graspd") push(`${id(obj)}: lacks the common label app.kubernetes.io/part-of=graspd`);
  }

  let graspdWorkers;
  for (const d of deployments) {
    const where = id(d);
    const spec = d.spec || {};
    const tmpl = spec.template || {};
    const podLabels = (tmpl.metadata && tmpl.metadata.labels) || {};
    if (!spec.selector || !matches(spec.selector.matchLabels, podLabels)) push(`${where}: selector does not match its own pod template labels`);
    const podSpec = tmpl.spec || {};
    for (const c of [...(podSpec.initContainers || []), ...(podSpec.containers || [])]) {
      checkContainerBasics(where, podSpec, c, push);
    }
    if (d.metadata.name === "graspd") {
      const c = (podSpec.containers || []).find((x) => x.name === "graspd");
      if (!c) push(`${where}: no container named graspd`);
      else {
        const r = checkGraspd(where, podSpec, c, configMaps, push, prod, (tmpl.metadata || {}).annotations);
        if (r) graspdWorkers = `--workers=${r.workers}, flags need ${r.neededMiB.toFixed(0)} MiB of limits.memory ${r.limit}`;
      }
      const anti = podSpec.affinity && podSpec.affinity.podAntiAffinity &&
        podSpec.affinity.podAntiAffinity.preferredDuringSchedulingIgnoredDuringExecution;
      if (!anti || !anti.length) push(`${where}: no preferred podAntiAffinity (replicas may share a node)`);
    }
    if (d.metadata.name === "graspd-redis") {
      const c = (podSpec.containers || []).find((x) => x.name === "redis");
      if (c) {
        const errors = [];
        const env = containerEnv(c, configMaps, errors);
        const args = (c.args || []).map((a) => expand(a, env, c, errors));
        errors.forEach((e) => push(`${where}: ${e}`));
        const i = args.indexOf("--maxmemory");
        const max = i >= 0 ? redisBytes(args[i + 1]) : NaN;
        const lim = quantity(c.resources && c.resources.limits && c.resources.limits.memory);
        if (!Number.isFinite(max)) push(`${where}: redis has no readable --maxmemory (it would grow until OOM-killed)`);
        else if (lim !== undefined && max > 0.8 * lim) push(`${where}: redis --maxmemory ${args[i + 1]} leaves < 20 % of limits.memory ${c.resources.limits.memory} for overhead`);
      }
    }
  }

  // Services select some Deployment's pods and target a port those pods expose.
  const services = byKind("Service");
  for (const s of services) {
    const where = id(s);
    const target = deployments.find((d) => matches(s.spec.selector, d.spec.template.metadata.labels));
    if (!target) {
      push(`${where}: selector ${JSON.stringify(s.spec.selector)} matches no Deployment's pod labels`);
      continue;
    }
    const ports = target.spec.template.spec.containers.flatMap((c) => c.ports || []);
    for (const p of s.spec.ports || []) {
      const t = p.targetPort === undefined ? p.port : p.targetPort;
      const ok = typeof t === "string" ? ports.some((cp) => cp.name === t) : ports.some((cp) => cp.containerPort === t);
      if (!ok) push(`${where}: port ${p.name || p.port} targets ${t}, which ${id(target)} does not expose`);
    }
  }
  if (graspd) {
    const planners = services.filter((s) => matches(s.spec.selector, graspd.spec.template.metadata.labels));
    if (!planners.some((s) => s.spec.clusterIP === "None")) push("no headless Service (clusterIP: None) over the graspd pods");
    if (!planners.some((s) => s.spec.clusterIP !== "None")) push("no ClusterIP Service over the graspd pods");
  }

  // Autoscaler and disruption budget.
  const hpas = byKind("HorizontalPodAutoscaler");
  for (const h of hpas) {
    const ref = h.spec.scaleTargetRef || {};
    if (!deployments.some((d) => d.kind === ref.kind && d.metadata.name === ref.name)) push(`${id(h)}: scaleTargetRef ${ref.kind}/${ref.name} is not rendered`);
    if (!(h.spec.minReplicas <= h.spec.maxReplicas)) push(`${id(h)}: minReplicas ${h.spec.minReplicas} > maxReplicas ${h.spec.maxReplicas}`);
  }
  const graspdHpa = hpas.find((h) => h.spec.scaleTargetRef && h.spec.scaleTargetRef.name === "graspd");
  const pdbs = byKind("PodDisruptionBudget");
  for (const p of pdbs) {
    const target = deployments.find((d) => matches(p.spec.selector && p.spec.selector.matchLabels, d.spec.template.metadata.labels));
    if (!target) push(`${id(p)}: selector matches no Deployment's pods`);
    if (p.spec.minAvailable !== undefined && p.spec.maxUnavailable !== undefined) push(`${id(p)}: sets both minAvailable and maxUnavailable`);
    if (target && target.metadata.name === "graspd" && typeof p.spec.minAvailable === "number") {
      const least = graspdHpa ? graspdHpa.spec.minReplicas : (target.spec.replicas === undefined ? 1 : target.spec.replicas);
      if (p.spec.minAvailable >= least) push(`${id(p)}: minAvailable ${p.spec.minAvailable} >= ${least} replicas would block every node drain`);
    }
  }
  if (graspd) {
    if (graspdHpa && graspd.spec.replicas !== undefined) push(`${id(graspd)}: sets replicas while HPA ${graspdHpa.metadata.name} manages it (every apply would reset the count)`);
    if (!graspdHpa && graspd.spec.replicas === undefined) push(`${id(graspd)}: no replicas and no HPA`);
    if (graspdHpa) {
      const cpuMetric = (graspdHpa.spec.metrics || []).some((m) => m.type === "Resource" && m.resource && m.resource.name === "cpu");
      if (!cpuMetric) push(`${id(graspdHpa)}: no CPU Resource metric`);
    }
  }
  if (prod) {
    if (!graspdHpa || !(graspdHpa.spec.minReplicas >= 3)) push("prod: the graspd HPA must keep minReplicas >= 3");
    const pdb = pdbs.find((p) => graspd && matches(p.spec.selector && p.spec.selector.matchLabels, graspd.spec.template.metadata.labels));
    if (!pdb || pdb.spec.minAvailable === undefined) push("prod: needs a PodDisruptionBudget with minAvailable over the graspd pods");
  }
  const namespaces = new Set(docs.filter((d) => d.kind !== "Namespace").map((d) => d.metadata.namespace));
  if (namespaces.size !== 1 || namespaces.has(undefined)) push(`objects must all be in one namespace (got ${[...namespaces].join(", ")})`);

  const summary = `${name}: ${docs.length} objects (${docs.map(id).join(", ")})` +
    (graspdWorkers ? `; graspd ${graspdWorkers}` : "");
  return { failures, summary };
}

// The graspd Deployment of a rendered overlay, turned into what `podman kube play` runs on a
// laptop: env values inlined from the ConfigMap (no ConfigMap object needed), the port
// published on 127.0.0.1:PORT, and the lifecycle hook dropped (podman's Kubernetes types may
// not know the sleep action). --redis stays: there is no Redis in the pod, which checks that
// graspd serves with its Redis unreachable (as while the Redis pod is starting).
function smoke(file, out, port, name) {
  const docs = loadDocs(file);
  const cms = Object.fromEntries(docs.filter((d) => d.kind === "ConfigMap").map((c) => [c.metadata.name, c]));
  const d = docs.find((x) => x.kind === "Deployment" && x.metadata.name === "graspd");
  if (!d) throw new Error(`no Deployment graspd in ${file}`);
  const errors = [];
  const c = d.spec.template.spec.containers.find((x) => x.name === "graspd");
  const env = containerEnv(c, cms, errors);
  if (errors.length) throw new Error(errors.join("; "));
  c.args = (c.args || []).map((a) => expand(a, env, c, errors));
  delete c.envFrom;
  delete c.lifecycle;
  // A name of our own for the emptyDir (podman keeps it as a named volume while the pod runs).
  for (const v of d.spec.template.spec.volumes || []) {
    for (const m of c.volumeMounts || []) if (m.name === v.name) m.name = `${name}-${v.name}`;
    v.name = `${name}-${v.name}`;
  }
  c.ports = [{ name: "grpc", containerPort: 50051, hostPort: Number(port), hostIP: "127.0.0.1", protocol: "TCP" }];
  d.spec.replicas = 1;
  d.metadata.name = name;
  delete d.metadata.namespace;
  fs.writeFileSync(out, yaml.dump(d, { lineWidth: 120 }));
  console.log((c.command || [])[0] || "");  // the entrypoint, for the caller's --helpfull probe
}

// Each rule must fire: mutate a passing prod render one way at a time and expect the
// failure. Guards against a check that silently never triggers.
function selftest(file) {
  const os = require("os");
  const path = require("path");
  const g = (docs) => docs.find((d) => d.kind === "Deployment" && d.metadata.name === "graspd");
  const flagsCm = (docs) => docs.find((d) => d.kind === "ConfigMap" && d.metadata.name.startsWith("graspd-flags"));
  const cases = [
    ["schema type error", "must be integer", (d) => { g(d).spec.template.spec.containers[0].ports[0].containerPort = "grpc"; }],
    ["missing resources", "has no resources.requests.cpu", (d) => { d.find((x) => x.metadata.name === "graspd-redis" && x.kind === "Deployment").spec.template.spec.containers[0].resources = {}; }],
    ["probe on wrong port", "readinessProbe probes port 50052", (d) => { g(d).spec.template.spec.containers[0].readinessProbe.grpc.port = 50052; }],
    ["short grace period", "terminationGracePeriodSeconds 12 must exceed", (d) => { g(d).spec.template.spec.terminationGracePeriodSeconds = 12; }],
    ["service selects nothing", "matches no Deployment's pod labels", (d) => { d.find((x) => x.kind === "Service" && x.metadata.name === "graspd-headless").spec.selector["app.kubernetes.io/name"] = "grasp"; }],
    ["flags exceed memory", "needed by the flags", (d) => { flagsCm(d).data.GRASPD_CACHE_BYTES = String(8 * 2 ** 30); }],
    ["undefined $(VAR)", "which no env/envFrom defines", (d) => { g(d).spec.template.spec.containers[0].args.push("--queue=$(GRASPD_NO_SUCH)"); }],
    ["writable root fs", "lacks readOnlyRootFilesystem", (d) => { g(d).spec.template.spec.containers[0].securityContext.readOnlyRootFilesystem = false; }],
    ["dev image in prod", "must be a released tag", (d) => { g(d).spec.template.spec.containers[0].image = "localhost/graspd:dev"; }],
    ["metrics port unannotated", "prometheus.io/scrape, port, path annotations", (d) => { g(d).spec.template.metadata.annotations["prometheus.io/port"] = "9091"; }],
    ["PDB blocks drains", "would block every node drain", (d) => { d.find((x) => x.kind === "PodDisruptionBudget").spec.minAvailable = 3; }],
  ];
  const base = loadDocs(file);
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "k8s-validate-"));
  let bad = 0;
  try {
    const clean = check("prod", file).failures;
    if (clean.length) throw new Error(`selftest needs a passing render, got: ${clean.join("; ")}`);
    for (const [label, expected, mutate] of cases) {
      const docs = JSON.parse(JSON.stringify(base));
      mutate(docs);
      const f = path.join(tmp, "mutated.yaml");
      fs.writeFileSync(f, docs.map((x) => yaml.dump(x)).join("---\n"));
      const failures = check("prod", f).failures;
      const hit = failures.find((x) => x.includes(expected));
      if (hit) console.log(`  caught ${label}: ${hit}`);
      else { console.error(`FAIL selftest: ${label} not caught (wanted "${expected}", got ${JSON.stringify(failures)})`); ++bad; }
    }
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  console.log(bad ? `selftest: ${bad} rule(s) did not fire` : `PASS selftest: all ${cases.length} mutations caught`);
  return bad ? 1 : 0;
}

function main(argv) {
  const [cmd, ...rest] = argv;
  if (cmd === "check" && rest.length > 0) {
    let failed = 0;
    for (const pair of rest) {
      const eq = pair.indexOf("=");
      if (eq <= 0) throw new Error(`expected NAME=FILE, got ${pair}`);
      const result = check(pair.slice(0, eq), pair.slice(eq + 1));
      const failures = Array.isArray(result) ? result : result.failures;
      if (!Array.isArray(result)) console.log(`  ${result.summary}`);
      for (const f of failures) console.error(`FAIL ${f}`);
      failed += failures.length;
      if (failures.length === 0) console.log(`PASS ${pair.slice(0, eq)}: schema + graspd rules`);
    }
    if (failed) {
      console.error(`${failed} problem(s) in the rendered manifests`);
      return 1;
    }
    return 0;
  }
  if (cmd === "selftest" && rest.length === 1) return selftest(rest[0]);
  if (cmd === "smoke" && rest.length === 4) {
    smoke(rest[0], rest[1], rest[2], rest[3]);
    return 0;
  }
  console.error("usage: validate.js check NAME=RENDERED.yaml ... | selftest RENDERED.yaml | smoke RENDERED.yaml OUT.yaml PORT NAME");
  return 2;
}

process.exitCode = main(process.argv.slice(2));
