#!/usr/bin/env bash
# buf curl against a running graspd (GRASPD_SERVER=host:port, as tests/clients/with_server.sh
# exports it) with no .proto files at all: every schema comes from the server's reflection
# service. Checks the health service, the service and method lists, a Plan on an inline mesh
# (level updates, then a force-closed result), an error status and the x-request-id echo.
#
#   tests/clients/with_server.sh build/server/graspd -- bash tests/clients/buf_curl_test.sh
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
: "${GRASPD_SERVER:?run this through tests/clients/with_server.sh}"
url="http://$GRASPD_SERVER"
python=/usr/bin/python3
buf="$repo/tools/buf/node_modules/.bin/buf"
if [[ ! -x "$buf" ]]; then  # as scripts/lint-proto.sh installs it (pinned in package.json)
  echo "buf_curl_test: installing buf into tools/buf/node_modules" >&2
  (cd "$repo/tools/buf" && npm install --no-audit --no-fund --loglevel=error >/dev/null)
fi

# An empty working directory: no buf.yaml or .proto file that buf could pick up instead.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

fail() {
  echo "buf_curl_test: FAIL: $*" >&2
  exit 1
}

# buf curl over plain-text HTTP/2 with the gRPC protocol, bounded in time.
bufcurl() {
  timeout 120 "$buf" curl --protocol grpc --http2-prior-knowledge "$@"
}

# Runs python code ($1) on the JSON documents of stdin (buf prints one per message); the code
# sees them as the list `docs` and fails with `assert`.
check_json() {
  "$python" -c '
import json, sys
text = sys.stdin.read()
decoder, docs, i = json.JSONDecoder(), [], 0
while True:
    while i < len(text) and text[i].isspace():
        i += 1
    if i == len(text):
        break
    doc, i = decoder.raw_decode(text, i)
    docs.append(doc)
exec(sys.argv[1])
' "$1"
}

# 1. Health.
bufcurl "$url/grpc.health.v1.Health/Check" >health.json || fail "Health/Check failed"
check_json 'assert docs == [{"status": "SERVING"}], docs' <health.json ||
  fail "health is not SERVING: $(cat health.json)"
echo "health: SERVING"

# 2. What reflection lists.
bufcurl --list-services "$url" >services.txt || fail "--list-services failed"
for service in graspd.v1.GraspPlanner grpc.health.v1.Health; do
  grep -qx "$service" services.txt || fail "$service not listed: $(cat services.txt)"
done
grep -q '^grpc\.reflection\.' services.txt || fail "no reflection service listed"
bufcurl --list-methods "$url" >methods.txt || fail "--list-methods failed"
for method in UploadMesh Plan EvaluateGrasp GetMesh; do
  grep -qx "graspd.v1.GraspPlanner/$method" methods.txt ||
    fail "GraspPlanner/$method not listed: $(cat methods.txt)"
done
echo "reflection: $(wc -l <services.txt) services, $(wc -l <methods.txt) methods"

# 3. Plan on an inline mesh: 2 runs on spot, each streaming its levels top first, then the result.
mesh="$repo/tests/data/meshes/spot.obj"
mesh_id=$(sha256sum "$mesh" | cut -d' ' -f1)
printf '{"inlineMesh": {"data": "%s", "fileName": "spot.obj"}, "restarts": 2, "seed": 3}' \
  "$(base64 -w0 "$mesh")" >plan_request.json
bufcurl -H "x-request-id: buf-curl-plan-1" -v -d @plan_request.json \
  "$url/graspd.v1.GraspPlanner/Plan" >plan.json 2>plan.err ||
  fail "Plan failed: $(tail -n 20 plan.err)"
MESH_ID="$mesh_id" check_json '
import os
updates = [d["levelUpdate"] for d in docs[:-1]]
assert all(set(d) == {"levelUpdate"} for d in docs[:-1]), "every message but the last is a LevelUpdate"
assert set(docs[-1]) == {"result"}, "the last message is the PlanResult"
result = docs[-1]["result"]
levels = len(result["levelFaces"])
assert levels >= 2 and result["levelFaces"][0] == 5856, result["levelFaces"]
assert len(updates) == 2 * levels, (len(updates), levels)
for run in (0, 1):
    mine = [u for u in updates if u.get("run", 0) == run]
    assert [u.get("level", 0) for u in mine] == list(range(levels - 1, -1, -1)), mine
    for u in mine:
        assert u["numLevels"] == levels and len(u["grasp"]["faces"]) == 3, u
assert result["meshId"] == os.environ["MESH_ID"], result["meshId"]
assert len(result["runs"]) == 2, result["runs"]
best = result["best"]
assert best["forceClosed"] is True and best["q"] > 0, best
assert len(best["faces"]) == 3 and all(0 <= f < 5856 for f in best["faces"]), best
print("plan: %d level updates, best faces %s, Q %.6f, force-closed" % (len(updates), best["faces"], best["q"]))
' <plan.json || fail "unexpected Plan output: $(head -c 2000 plan.json)"
# The server sends the client's request id back (buf -v prints response headers with "< ").
grep -qi '^buf: < .*x-request-id: buf-curl-plan-1' plan.err ||
  fail "x-request-id not echoed: $(grep -i 'request-id' plan.err || true)"
echo "request id: echoed"

# 4. The planned mesh is now stored under its SHA-256; an unknown id is NOT_FOUND.
printf '{"meshId": "%s"}' "$mesh_id" >get_request.json
bufcurl -d @get_request.json "$url/graspd.v1.GraspPlanner/GetMesh" >get.json ||
  fail "GetMesh of the inline mesh failed: $(cat get.json)"
check_json 'assert docs[0]["stats"]["faces"] == "5856", docs' <get.json ||
  fail "unexpected GetMesh output: $(cat get.json)"
if bufcurl -d '{"meshId": "ffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffff"}' "$url/graspd.v1.GraspPlanner/GetMesh" >missing.json \
  2>missing.err; then
  fail "GetMesh of an unknown id succeeded: $(cat missing.json)"
fi
grep -q '"not_found"' missing.json missing.err || fail "not NOT_FOUND: $(cat missing.json missing.err)"
echo "get mesh: stored under its SHA-256; unknown id is not_found"
echo "buf_curl_test: OK ($("$buf" --version))"
