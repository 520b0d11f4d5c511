#!/usr/bin/env bash
# Validates deploy/ (Kustomize base + overlays):
#   1. renders every deploy/overlays/*/ with `kubectl kustomize` (fails on a render error);
#   2. validates every rendered object against the Kubernetes JSON schemas (kubernetes-models,
#      pinned in tools/k8s-validate/package.json, installed into tools/k8s-validate/node_modules
#      on first use) and graspd's own rules (resources everywhere, gRPC probes on the gRPC port,
#      grace period > preStop + --grace_seconds, flags that fit the memory limit, Services and
#      PDB/HPA that select/target the Deployment, non-root/read-only/no-capabilities, prod
#      replicas/PDB/image); tools/k8s-validate/validate.js says what each rule is;
#   3. a self-test: every rule must fire on a mutated copy of the prod render;
#   4. if podman and the image localhost/graspd:dev are there, runs the dev overlay's graspd
#      Deployment as a pod with `podman kube play`, checks gRPC health on the published port
#      with graspctl, plans the bunny through it (its --redis points at nothing: graspd must
#      serve without Redis), stops the pod (SIGTERM drain, expects exit 0) and removes it.
#      No image: prints "skipped: no image" and step 4 counts as passed.
#
#   scripts/validate-deploy.sh [--no-smoke]
#
# Exit 0 iff 1-3 pass and 4 passes or is skipped. Every wait is bounded; the pod, its manifest
# and the temporary files are removed on every exit path.
set -euo pipefail
cd "$(dirname "$0")/.."

smoke=1
case "${1:-}" in
  "") ;;
  --no-smoke) smoke=0 ;;
  *) echo "usage: scripts/validate-deploy.sh [--no-smoke]" >&2; exit 2 ;;
esac

tools=tools/k8s-validate
image="${GRASPD_IMAGE:-localhost/graspd:dev}"
work="$(mktemp -d "${TMPDIR:-/tmp}/validate-deploy.XXXXXX")"
podman_cmd=()
kube_file=""
cleanup() {
  local rc=$?
  if [[ -n "$kube_file" && -f "$kube_file" ]]; then
    timeout 90 "${podman_cmd[@]}" kube down "$kube_file" >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() { echo "validate-deploy: FAIL: $*" >&2; exit 1; }

# Debian 12 ships no kubectl recent enough (its kubernetes-client is 1.20): where there is none,
# say so and skip, unless GRASPD_REQUIRE_KUBECTL=1.
if ! command -v kubectl >/dev/null; then
  [[ "${GRASPD_REQUIRE_KUBECTL:-0}" == 1 ]] && fail "kubectl not found (need >= 1.27)"
  echo "validate-deploy: SKIPPED: kubectl not found; install kubectl >= 1.27 (with its" \
    "built-in kustomize) to validate deploy/" >&2
  exit 0
fi
command -v node >/dev/null || fail "node not found"
if [[ ! -d "$tools/node_modules/kubernetes-models" || ! -d "$tools/node_modules/js-yaml" ]]; then
  echo "validate-deploy: installing $tools (npm ci)"
  (cd "$tools" && timeout 300 npm ci --no-audit --no-fund --loglevel=error >/dev/null) ||
    fail "npm ci in $tools failed"
fi

# 1. Render.
pairs=()
for dir in deploy/overlays/*/; do
  name="$(basename "$dir")"
  out="$work/$name.yaml"
  if ! kubectl kustomize "$dir" >"$out" 2>"$work/$name.err"; then
    cat "$work/$name.err" >&2
    fail "kubectl kustomize $dir did not render"
  fi
  echo "rendered $dir: $(grep -c '^kind:' "$out") objects"
  pairs+=("$name=$out")
done
[[ ${#pairs[@]} -gt 0 ]] || fail "no overlays under deploy/overlays/"
[[ -f "$work/dev.yaml" && -f "$work/prod.yaml" ]] || fail "expected overlays dev and prod"

# 2. Schemas + our rules.  3. Self-test of the rules.
node "$tools/validate.js" check "${pairs[@]}" || fail "rendered manifests have problems (listed above)"
node "$tools/validate.js" selftest "$work/prod.yaml" || fail "a validation rule did not fire"

# 4. Smoke run of the dev Deployment.
if [[ $smoke -eq 0 ]]; then
  echo "kube play: skipped (--no-smoke)"
  exit 0
fi
if [[ -x docker/podman.sh ]]; then
  podman_cmd=(docker/podman.sh)          # the project's podman settings and image storage
elif command -v podman >/dev/null; then
  podman_cmd=(podman)
else
  echo "kube play: skipped: no image (podman not installed)"
  exit 0
fi
if ! timeout 60 "${podman_cmd[@]}" image exists "$image"; then
  echo "kube play: skipped: no image ($image not in ${podman_cmd[*]} storage)"
  exit 0
fi
graspctl=build/client/graspctl
[[ -x "$graspctl" ]] || fail "$graspctl not built (scripts/build.sh); needed for the health check"

port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
name="graspd-smoke-$$"
kube_file="$work/$name.yaml"
entrypoint="$(node "$tools/validate.js" smoke "$work/dev.yaml" "$kube_file" "$port" "$name")"
if [[ "$image" != localhost/graspd:dev ]]; then
  sed -i "s#image: localhost/graspd:dev#image: $image#" "$kube_file"
fi

# The rendered args pass --redis*; an image built before graspd had those flags would exit 2
# (unknown flag). Say so before the run fails on it.
help="$(timeout 60 "${podman_cmd[@]}" run --rm --entrypoint "$entrypoint" "$image" --helpfull 2>&1 || true)"
if ! grep -qE -- '--redis[ (]' <<<"$help"; then
  echo "validate-deploy: WARNING: graspd in $image has no --redis flag: the rendered Deployments" \
    "(which pass --redis=\$(GRASPD_REDIS)) would not start with this image" >&2
fi

echo "kube play: dev Deployment graspd as pod $name, 127.0.0.1:$port -> 50051 (--redis kept, no Redis in the pod: graspd must serve without it)"
if ! timeout 120 "${podman_cmd[@]}" kube play "$kube_file" >"$work/play.log" 2>&1; then
  cat "$work/play.log" >&2
  fail "podman kube play failed"
fi
pod="$("${podman_cmd[@]}" pod ps --filter "name=$name" --format '{{.Name}}' | head -1)"
ctr="$("${podman_cmd[@]}" ps -a --filter "pod=$pod" --format '{{.Names}}' | grep -v -- '-infra$' | head -1)"
[[ -n "$pod" && -n "$ctr" ]] || fail "kube play left no pod/container named $name"

healthy=0
for _ in $(seq 1 30); do    # ~30 s at most
  if timeout 5 "$graspctl" health --server "127.0.0.1:$port" --timeout 2 >/dev/null 2>&1; then
    healthy=1
    break
  fi
  sleep 1
done
if [[ $healthy -ne 1 ]]; then
  "${podman_cmd[@]}" logs "$ctr" 2>&1 | tail -20 >&2 || true
  fail "graspd in pod $pod did not answer health on 127.0.0.1:$port within 30 s"
fi
echo "health \"\": $(timeout 5 "$graspctl" health --server "127.0.0.1:$port" --timeout 2 2>&1)"
echo "health graspd.v1.GraspPlanner: $(timeout 5 "$graspctl" health --server "127.0.0.1:$port" --service graspd.v1.GraspPlanner --timeout 2 2>&1)"
timeout 5 "$graspctl" health --server "127.0.0.1:$port" --service graspd.v1.GraspPlanner --timeout 2 >/dev/null ||
  fail "graspd.v1.GraspPlanner not SERVING"

# A real plan through the pod: upload, hierarchy build and solve under the read-only root,
# the dropped capabilities and the dev memory limit.
plan_out="$(timeout 120 "$graspctl" plan tests/data/meshes/stanford-bunny.obj --server "127.0.0.1:$port" \
  --r 0.133 --seed 1 --timeout 60 2>&1)" || { echo "$plan_out" >&2; fail "graspctl plan against the pod failed"; }
echo "plan (bunny, r = 0.133, seed 1): $(echo "$plan_out" | tail -3 | tr '\n' ' ')"

# Drain: SIGTERM via pod stop; graspd must exit 0 well within the grace period.
timeout 90 "${podman_cmd[@]}" pod stop -t 60 "$pod" >/dev/null
exit_code="$("${podman_cmd[@]}" inspect --format '{{.State.ExitCode}}' "$ctr")"
echo "graspd log:"
"${podman_cmd[@]}" logs "$ctr" 2>&1 | sed 's/^/  /' | tail -8
[[ "$exit_code" == 0 ]] || fail "graspd exited $exit_code after SIGTERM (want 0)"
timeout 90 "${podman_cmd[@]}" kube down "$kube_file" >/dev/null
kube_file=""
echo "kube play: PASS (health SERVING on 127.0.0.1:$port, SIGTERM -> exit 0, pod removed)"
