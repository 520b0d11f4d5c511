#!/usr/bin/env bash
# CI smoke run of graspd-load against the server in $GRASPD_SERVER (tests/clients/with_server.sh):
# ~3 s closed loop, 4 streams, on one mesh; then checks the JSON report and the PNG plot.
#
#   smoke_test.sh GRASPD_LOAD_BIN MESH OUT_DIR
set -euo pipefail
load_bin="$1"
mesh="$2"
out="$3"
mkdir -p "$out"
rm -f "$out/load.json" "$out/load.png"
"$load_bin" --server "$GRASPD_SERVER" --mesh "$mesh" --streams 4 --duration_s 3 \
  --mix plan=8,evaluate=1,upload=1 --seed 7 --json "$out/load.json" --plot "$out/load.png"
/usr/bin/python3 - "$out/load.json" "$out/load.png" <<'PY'
import json, os, sys
report = json.load(open(sys.argv[1]))
codes = report["status_counts"]
assert codes.get("OK", 0) > 0, f"no OK requests: {codes}"
bad = {k: v for k, v in codes.items() if k not in ("OK", "RESOURCE_EXHAUSTED")}
assert not bad, f"unexpected status codes: {bad}"
assert report["ok"] == codes["OK"]
assert report["requests"] == sum(codes.values())
for name, rpc in report["rpcs"].items():
    for key in ("latency_ms", "ok_latency_ms"):
        l = rpc[key]
        if l["count"] == 0:
            continue
        seq = [l["p50"], l["p90"], l["p99"], l["p999"], l["max"]]
        assert all(a <= b for a, b in zip(seq, seq[1:])), f"{name} {key} not ordered: {seq}"
        assert seq[0] > 0, f"{name}: zero latency"
assert "plan" in report["rpcs"] and report["rpcs"]["plan"]["ok"] > 0
assert report["server_samples"], "GetServerStats was never polled"
assert report["server_rss_bytes"]["max"] > 0
final = report["server_stats_final"]
plans = sum(int(c["count"]) for c in final["requests"] if c["rpc"] == "Plan" and c["code"] == "OK")
assert int(final["plan_solve_ms"]["count"]) == plans, (final["plan_solve_ms"], plans)
assert os.path.getsize(sys.argv[2]) > 1000, "the PNG is missing or empty"
with open(sys.argv[2], "rb") as f:
    assert f.read(8) == b"\x89PNG\r\n\x1a\n", "not a PNG"
print(f"smoke OK: {report['requests']} requests, {report['throughput_rps']:.1f} OK/s, {codes}")
PY
