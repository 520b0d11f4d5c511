#!/usr/bin/env python3
"""Plots a graspd-load JSON report: latency distribution per RPC and time series of throughput,
latency and server RSS. Uses Debian's python3-matplotlib (headless, Agg backend).

    python3 bench/load/plot_load.py load.json load.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        print("usage: plot_load.py REPORT.json OUT.png", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        report = json.load(f)
    cfg = report["config"]
    title = (f"graspd-load: {cfg['mode']} loop, "
             + (f"{cfg['streams']} streams" if cfg["mode"] == "closed" else f"{cfg['rate']} req/s")
             + f", {report['requests']} requests in {report['elapsed_s']:.1f} s, "
             + f"{report['throughput_rps']:.1f} OK/s")
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    fig.suptitle(title)

    ax = axes[0][0]
    for name, samples in sorted(report.get("latency_samples_ms", {}).items()):
        if not samples:
            continue
        xs = sorted(samples)
        ys = [(i + 1) / len(xs) for i in range(len(xs))]
        ax.plot(xs, ys, label=f"{name} (p99 {report['rpcs'][name]['latency_ms']['p99']:.1f} ms)")
    ax.set_xscale("log")
    ax.set_xlabel("latency (ms)")
    ax.set_ylabel("fraction of calls ≤ x")
    ax.set_title("latency distribution (CDF)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")

    series = report.get("timeseries", [])
    ts = [s["t"] for s in series]
    ax = axes[0][1]
    ax.plot(ts, [s.get("ok_per_s", s["ok"]) for s in series], label="OK/s")
    ax.plot(ts, [s.get("errors_per_s", s["errors"]) for s in series], label="errors/s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("completions per second")
    ax.set_title("throughput")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")

    ax = axes[1][0]
    ax.plot(ts, [s["p50_ms"] for s in series], label="p50")
    ax.plot(ts, [s["p99_ms"] for s in series], label="p99")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("latency of OK calls (ms)")
    ax.set_title("latency over time")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")

    ax = axes[1][1]
    samples = report.get("server_samples", [])
    st = [s["t"] for s in samples]
    ax.plot(st, [s["rss_bytes"] / 2**20 for s in samples], color="tab:red", label="RSS (MiB)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("server RSS (MiB)")
    ax.set_ylim(bottom=0)
    ax.set_title("server RSS and queue")
    ax2 = ax.twinx()
    ax2.plot(st, [s["queue_depth"] for s in samples], color="tab:gray", label="queue depth")
    ax2.set_ylabel("queue depth")
    ax.legend(loc="upper left", fontsize="small")
    ax2.legend(loc="upper right", fontsize="small")

    fig.tight_layout()
    fig.savefig(argv[2], dpi=80)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
