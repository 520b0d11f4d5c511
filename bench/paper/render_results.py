#!/usr/bin/python3
"""Writes RESULTS.md (and summary.json) from the JSON of paper_experiments, with the paper's
numbers beside ours.

usage: render_results.py OUT_DIR [RAW_DIR] [--keep-missing]
  reads RAW_DIR (default OUT_DIR/raw)/*.json, writes OUT_DIR/RESULTS.md and OUT_DIR/summary.json;
  figures are OUT_DIR/figures/*.png.
  --keep-missing: an experiment whose JSON is not in RAW_DIR keeps its section of the existing
  OUT_DIR/RESULTS.md and its entry of OUT_DIR/summary.json unchanged (and, without A's JSON, the
  heading part too, which reads A): to add or redo one experiment over a committed run whose
  large raw JSON (A, C, D, G) is not committed. Without it every JSON must be there.

The paper's numbers (PAPER below) are typed in from its text and its Fig. 6 table. Our copy of
the paper has the figure captions but not the figures, so nothing here is read off a plot:
where the paper only shows a plot, we quote what its text says about it.
"""
import json
import os
import re
import sys

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_paper import FIGURES, FIGURES_H, bootstrap_median_ci  # noqa: E402

# The paper's Fig. 6 (Sec. V-B, bunny): per number of coarsening steps u, {level: value},
# level 0 = the input mesh. The paper's table has columns 0 1 2 3 4 6 8 10 only. Its u = 8 row
# of maxima has 6 values for 7 columns in our copy, so which level each belongs to is unknown.
PAPER_MAX_STEPS = {
    10: dict(zip([0, 1, 2, 3, 4, 6, 8, 10], [5, 5, 4, 5, 7, 5, 5, 6])),
    8: None,  # "6 6 5 6 4 6" for levels 0 1 2 3 4 6 8 (one value missing)
    6: dict(zip([0, 1, 2, 3, 4, 6], [4, 4, 5, 6, 5, 6])),
    4: dict(zip(range(5), [6, 5, 7, 5, 6])),
    3: dict(zip(range(4), [7, 10, 8, 6])),
    2: dict(zip(range(3), [6, 7, 6])),
    1: dict(zip(range(2), [16, 6])),
    0: {0: 38},
}
PAPER_AVG_STEPS = {
    10: dict(zip([0, 1, 2, 3, 4, 6, 8, 10], [2.6, 2.6, 2.5, 2.5, 2.7, 2.1, 2.4, 3.4])),
    8: dict(zip([0, 1, 2, 3, 4, 6, 8], [3.0, 2.8, 2.2, 3.1, 2.9, 2.6, 3.4])),
    6: dict(zip([0, 1, 2, 3, 4, 6], [2.6, 2.7, 2.6, 2.5, 2.5, 3.4])),
    4: dict(zip(range(5), [3.0, 3.0, 3.0, 2.6, 3.4])),
    3: dict(zip(range(4), [3.0, 3.4, 2.8, 3.4])),
    2: dict(zip(range(3), [3.3, 3.1, 3.4])),
    1: dict(zip(range(2), [4.7, 3.4])),
    0: {0: 10.6},
}


def load(raw, name):
    with open(os.path.join(raw, name + ".json")) as f:
        return json.load(f)


def med(xs):
    return float(np.median(xs)) if len(xs) else float("nan")


def iqr(xs):
    if not len(xs):
        return "–"
    q1, q3 = np.percentile(xs, [25, 75])
    return "%.4f–%.4f" % (q1, q3)


def bootstrap_mean_ci(values, resamples=2000, seed=2014):
    v = np.asarray(values, dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, len(v), size=(resamples, len(v)))].mean(axis=1)
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def with_ci(x, ci):
    """'0.0463 [0.0460, 0.0517]'"""
    if x != x:
        return "–"
    return "%.4f [%.4f, %.4f]" % (x, ci[0], ci[1])


def pct(xs):
    xs = list(xs)
    return 100.0 * sum(bool(x) for x in xs) / max(1, len(xs))


def f4(x):
    return "–" if x != x else "%.4f" % x


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def fig(key, caption):
    return "![%s](figures/%s)\n\n*%s*" % (key, FIGURES[key], caption)


def objname(o):
    return "%s → `%s`" % (o["paper_name"], o["mesh"])


def section_a(a, summary):
    steps = a["coarsening_steps"]
    header = ["u"] + ["%s: reachable %% (R ≤ 1.01 r) / median Q (IQR)" % o["object"]["paper_name"]
                      for o in a["objects"]]
    rows, s = [], {}
    for k, u in enumerate(steps):
        row = [str(u)]
        for o in a["objects"]:
            runs = o["settings"][k]["runs"]
            q = [r["q"] for r in runs if r["reachable"]]
            share = pct([r["reachable"] for r in runs])
            near = pct([r["reachability"] <= 1.01 * 0.5 for r in runs])
            row.append("%.0f %% (%.0f %%) / %s (%s)" % (share, near, f4(med(q)), iqr(q)))
            s.setdefault(o["object"]["paper_name"], {})[u] = {
                "reachable_pct": share, "within_1pct_pct": near, "median_q": med(q),
                "force_closed_pct": pct(r["force_closed"] for r in runs)}
        rows.append(row)
    summary["A"] = s
    lv = ["%s: %s" % (o["object"]["paper_name"],
                      "/".join(str(x["hierarchy"]["levels"] - 1) for x in o["settings"]))
          for o in a["objects"]]
    mins = {n: min(v["reachable_pct"] for v in d.values()) for n, d in s.items()}
    above2 = {n: min(v["reachable_pct"] for u, v in d.items() if u > 2) for n, d in s.items()}
    best_u = {n: max(d, key=lambda u: (d[u]["reachable_pct"], -u)) for n, d in s.items()}
    q_trend = {n: (d[0]["median_q"], d[1]["median_q"], d[steps[-1]]["median_q"])
               for n, d in s.items()}
    runs = len(a["objects"][0]["settings"][0]["runs"])
    # Where reachability is lost: R at the end of the top level's climb (on the top level),
    # after the extension onto level 0 (Eq. 5, the start of level 0's climb) and at the end.
    lost_header = ["u"] + ["%s: top end / extended to L0 / final" % o["object"]["paper_name"]
                           for o in a["objects"]]
    lost_rows = []
    for k, u in enumerate(steps):
        if u == 0:
            continue
        row = [str(u)]
        for o in a["objects"]:
            rs = o["settings"][k]["runs"]
            row.append("%.0f %% / %.0f %% / %.0f %%" % (
                pct(r["levels"][0]["reach_end"] <= 0.5 for r in rs),
                pct(r["levels"][-1]["reach_start"] <= 0.5 for r in rs),
                pct(r["reachable"] for r in rs)))
            s[o["object"]["paper_name"]][u]["top_end_reachable_pct"] = pct(
                r["levels"][0]["reach_end"] <= 0.5 for r in rs)
            s[o["object"]["paper_name"]][u]["extended_reachable_pct"] = pct(
                r["levels"][-1]["reach_start"] <= 0.5 for r in rs)
        lost_rows.append(row)
    return "\n\n".join([
        "## A. Varying the number of levels (Sec. V-A, Fig. 4 and 5)",
        "**Setup.** Every object; u = 0, 1, 2, 3, 4, 6, 8, 10 coarsening steps, top level %d "
        "faces, r = 0.5, η = 1 (not adaptive), μ = 1, α = 4, m = 3; %d random top-level "
        "starts per setting (the same base seed, so a re-run gives the same numbers). Coarsening "
        "steps actually built (the simplifier may stop early): %s." % (
            a["objects"][0]["settings"][4]["hierarchy"]["level_faces"][-1], runs, "; ".join(lv)),
        table(header, rows),
        "**Paper (text; figures not in our copy).** \"In each setup at least 73% of the grasps "
        "were reachable\"; for bunny, plane and homer \"over 90% for more than 2 coarsening "
        "levels\"; the maximum \"generally reached for level 6 or 8\". Fig. 5: \"grasp quality "
        "is increased and variance reduced as the number of levels is increased\", and one "
        "coarsening step already improves considerably over hill climbing on level 0 alone.",
        "**Ours, in the paper's terms.** Lowest reachable share over all settings: %s. Lowest "
        "share for u > 2: %s. Highest share at u = %s (first u on ties). Median Q of reachable "
        "grasps at u = 0 → 1 → %d: %s." % (
            ", ".join("%s %.0f %%" % kv for kv in mins.items()),
            ", ".join("%s %.0f %%" % kv for kv in above2.items()),
            ", ".join("%s %d" % kv for kv in best_u.items()), steps[-1],
            "; ".join("%s %s → %s → %s" % (n, f4(t[0]), f4(t[1]), f4(t[2]))
                      for n, t in q_trend.items())),
        "**Where reachability is lost** (share of runs with R ≤ r at three points: the end of "
        "the top level's climb, measured on the top level; the grasp extended onto the input "
        "mesh by Eq. 5, where level 0's climb starts; the answer):",
        table(lost_header, lost_rows),
        fig("fig4", "Share of reachable grasps per number of coarsening steps."),
        fig("fig5", "Q of the reachable grasps (box plots: median, quartiles, 1.5 IQR "
                    "whiskers, outliers)."),
        DISCUSSION["A"],
    ])


def section_b(b, summary):
    table_rows = b["steps_table"]
    maxl = max(r["levels"] for r in table_rows)
    header = ["u"] + ["L%d" % j for j in range(maxl)]
    rows_max, rows_avg = [], []
    for r in sorted(table_rows, key=lambda r: -r["coarsening_steps"]):
        u = r["coarsening_steps"]
        pm, pa = PAPER_MAX_STEPS.get(u), PAPER_AVG_STEPS.get(u)
        cm, ca = [str(u)], [str(u)]
        for j in range(maxl):
            if j >= r["levels"]:
                cm.append("")
                ca.append("")
                continue
            cm.append("%d (%s)" % (r["max_steps"][j], "?" if pm is None else pm.get(j, "–")))
            ca.append("%.1f (%s)" % (r["avg_steps"][j], (pa or {}).get(j, "–")))
        rows_max.append(cm)
        rows_avg.append(ca)
    nb = b["neighbours"]
    nrows = [[s["level"], s["faces"], "%.2f" % s["mean"], s["median"],
              "%d–%d" % (s["q1"], s["q3"]), "%d–%d" % (s["min"], s["max"])] for s in nb]
    summary["B"] = {"steps": table_rows,
                    "neighbour_means": [s["mean"] for s in nb]}
    avg2 = [v for r in table_rows if r["coarsening_steps"] >= 2 for v in r["avg_steps"][:-1]]
    tops = [r["avg_steps"][-1] for r in table_rows if r["coarsening_steps"] >= 1]
    return "\n\n".join([
        "## B. Empirical complexity (Sec. V-B, Fig. 6 and 7)",
        "**Setup.** A's %s runs (%s), as in the paper. A *step* is one scan of the "
        "neighbourhood product (an iteration of Alg. 2, including the last scan, which finds "
        "no improvement). Columns are levels: L0 is the input mesh (refined last), the highest "
        "column of a row its top level (where the random start is). Cells: **ours (paper)**; "
        "– = a level the paper's table has no column for (it shows levels 0 1 2 3 4 6 8 10); "
        "? = the paper's u = 8 row of maxima has 6 values for 7 columns in our copy." % (
            b["object"]["paper_name"], b["object"]["mesh"]),
        "**Maximum steps per level**",
        table(header, rows_max),
        "**Average steps per level**",
        table(header, rows_avg),
        "Ours: for u ≥ 2, the average steps on the levels below the top range %.1f–%.1f "
        "(paper: \"stabilized between 2.5 and 3.1\"); on the top level %.1f–%.1f (paper: 3.4 "
        "in every row)." % (min(avg2), max(avg2), min(tops), max(tops)) if avg2 else "",
        "**1st-order neighbours per level** (faces sharing a vertex with the face, SPEC.md), "
        "%s with %d coarsening steps:" % (b["object"]["mesh"],
                                          b["neighbour_hierarchy"]["levels"] - 1),
        table(["level", "faces", "mean", "median", "IQR", "min–max"], nrows),
        "**Paper.** \"The average number of 1st-order neighbors did not change for different "
        "levels\" (Fig. 7; its values are not in the text).",
        fig("fig6", "Maximum and average hill-climbing steps per level, per number of "
                    "coarsening steps."),
        fig("fig7", "1st-order neighbour counts per level (whiskers min/max, triangle mean)."),
        DISCUSSION["B"],
    ])


def section_c(c, summary):
    objs = sorted(c["objects"], key=lambda o: o["object"]["faces"])
    rows, s = [], {}
    for o in objs:
        q = [r["q"] for r in o["runs"]]
        s[o["object"]["paper_name"]] = {"median_q": med(q), "std_q": float(np.std(q))}
        rows.append([objname(o["object"]), o["object"]["faces"], o["object"]["paper_faces"],
                     len(q), f4(med(q)), iqr(q), "%.4f" % np.std(q),
                     "%.0f %%" % pct(r["force_closed"] for r in o["runs"])])
    summary["C"] = s
    return "\n\n".join([
        "## C. Complexity of objects (Sec. V-C, Fig. 8)",
        "**Setup.** As A, but r = 1.0 and u = 4 only (η = 1, not adaptive); random starts.",
        table(["object → mesh", "faces (ours)", "faces (paper)", "runs", "median Q", "IQR",
               "std Q", "force-closed"], rows),
        "**Paper.** \"The grasp quality variance increases with the complexity of the "
        "object\" (Fig. 8; no values in the text).",
        fig("fig8", "Q per object, sorted by face count."),
        DISCUSSION["C"],
    ])


def section_d(d, summary):
    rows, s = [], {}
    for st in d["settings"]:
        runs = st["runs"]
        q = [r["q"] for r in runs]
        full = [r["evals"]["full"] for r in runs]
        cand = [r["evals"]["full"] + r["evals"]["bounded"] for r in runs]
        steps = [sum(x["steps"] for x in r["levels"]) for r in runs]
        secs = [r["seconds"] for r in runs]
        s[st["setting"]] = {"median_q": med(q), "mean_full": float(np.mean(full)),
                            "mean_candidates": float(np.mean(cand)),
                            "force_closed_pct": pct(r["force_closed"] for r in runs)}
        rows.append([st["setting"], len(runs), "%.0f %%" % pct(r["force_closed"] for r in runs),
                     "%.0f %%" % pct(r["reachable"] for r in runs), f4(med(q)), iqr(q),
                     "%.0f" % np.mean(full), "%.3g" % np.mean(cand), "%.1f" % np.mean(steps),
                     "%.2f" % med(secs)])
    summary["D"] = s
    return "\n\n".join([
        "## D. Neighbourhood orders (Sec. V-D, Fig. 9)",
        "**Setup.** %s, r = 0.133, u = 4, random starts (run i starts from the same top-level "
        "grasp for every order). Runs per order: %s (the first ones of the same sequence; "
        "the costly orders got fewer: one η = 4 run compares ~10⁸ grasps here). *Exact Q* counts Q computations (the costly part); *candidates* adds the "
        "grasps our branch and bound settled by an upper bound without computing Q — what an "
        "implementation without bounds, like the paper's, would have evaluated (look-up-table "
        "hits excluded in both)." % (objname(d["object"]), ", ".join(
            "η = %s: %d" % (st["setting"], len(st["runs"])) for st in d["settings"])),
        table(["η", "runs", "force-closed", "reachable", "median Q", "IQR", "mean exact Q",
               "mean candidates", "mean steps (all levels)", "median s/run"], rows),
        "**Paper.** The 1st order leaves \"many unstable grasps\" at this small r; the variance "
        "of Q shrinks beyond the 1st order; larger neighbourhoods cost more evaluations, \"not "
        "dramatically\", since they converge in fewer steps; Sec. V-E adds that the method "
        "\"requires less than 40.000 grasp quality evaluations on average\".",
        fig("fig9", "Final Q and evaluations per run for each neighbourhood order."),
        DISCUSSION["D"],
    ])


def section_e(e, summary):
    rows, s, lines = [], {}, []
    for o in e["objects"]:
        name = o["object"]["paper_name"]
        ours = [r["q"] for r in o["ours"]]
        ours_reach = [r["q"] for r in o["ours"] if r["reachable"]]
        samp = [b["q"] for b in o["sampling"]]
        t_ours = [r["seconds"] for r in o["ours"]]
        t_samp = [b["seconds"] for b in o["sampling"]]
        t_plain = [b["seconds"] for b in o["sampling_plain"]]
        wins = np.mean([a > b for a in ours_reach for b in samp]) * 100 if ours_reach else 0
        # Paired by index, an unreachable answer of ours counts as a loss.
        paired = np.mean([r["reachable"] and r["q"] > b["q"]
                          for r, b in zip(o["ours"], o["sampling"])]) * 100
        s[name] = {"median_q_ours": med(ours), "median_q_ours_reachable": med(ours_reach),
                   "median_q_sampling": med(samp),
                   "median_q_ours_reachable_ci95": bootstrap_median_ci(ours_reach),
                   "median_q_sampling_ci95": bootstrap_median_ci(samp),
                   "mean_q_ours_reachable": float(np.mean(ours_reach)) if ours_reach else None,
                   "mean_q_sampling": float(np.mean(samp)),
                   "reachable_pct_ours": pct(r["reachable"] for r in o["ours"]),
                   "wins_pct": float(wins), "median_s_ours": med(t_ours),
                   "median_s_sampling": med(t_samp), "median_s_plain": med(t_plain)}
        mean_or = float(np.mean(ours_reach)) if ours_reach else float("nan")
        rows += [
            [objname(o["object"]), "ours (adaptive, u = 4, random start), all runs", len(ours),
             "%.0f %%" % pct(r["reachable"] for r in o["ours"]),
             with_ci(float(np.mean(ours)), bootstrap_mean_ci(ours)),
             with_ci(med(ours), bootstrap_median_ci(ours)),
             "%.3f / %.3f" % (med(t_ours), max(t_ours)),
             "%.0f" % np.mean([r["evals"]["full"] for r in o["ours"]])],
            ["", "ours, reachable runs only", len(ours_reach), "100 %",
             with_ci(mean_or, bootstrap_mean_ci(ours_reach)),
             with_ci(med(ours_reach), bootstrap_median_ci(ours_reach)), "", ""],
            ["", "best of %d reachable random grasps" % e["samples_per_batch"], len(samp),
             "100 %", with_ci(float(np.mean(samp)), bootstrap_mean_ci(samp)),
             with_ci(med(samp), bootstrap_median_ci(samp)),
             "%.3f / %.3f" % (med(t_samp), max(t_samp)),
             "%.0f" % np.mean([b["full_evals"] for b in o["sampling"]])],
            ["", "the same without bound-based skipping (first %d batches)" % len(t_plain),
             len(t_plain), "100 %", "", "", "%.3f / %.3f" % (med(t_plain), max(t_plain)),
             "%.0f" % np.mean([b["full_evals"] for b in o["sampling_plain"]])],
        ]
        lo_o, hi_o = bootstrap_median_ci(ours_reach)
        lo_s, hi_s = bootstrap_median_ci(samp)
        verdict = ("ours higher, the intervals apart" if lo_o > hi_s else
                   "sampling higher, the intervals apart" if hi_o < lo_s
                   else "the intervals overlap")
        lines.append("%s: ours (reachable) beat a batch in %.0f %% of all pairs, in %.0f %% of the "
                     "runs paired by index (an unreachable run counts as a loss); medians %s vs. "
                     "%s: %s" % (name, wins, paired, f4(med(ours_reach)), f4(med(samp)), verdict))
    summary["E"] = s
    n_runs = len(e["objects"][0]["ours"])
    return "\n\n".join([
        "## E. Comparison to random sampling (Sec. V-E, Fig. 10)",
        "**Setup.** Every object (the paper ran the plane only), r = 0.133; ours: adaptive η, "
        "u = 4, random start, the paper's soft penalty; baseline: the best Q of %d uniformly "
        "drawn *reachable* grasps (R ≤ r) of the input mesh. %d runs each per object, every run "
        "with its own seed, %d runs at a time on the 2 cores (wall time is per run). The "
        "baseline skips the hull of samples that a bound proves cannot beat the best so far "
        "(the result is identical, checked on the plain batches); the plain batches compute "
        "every sample's Q, as the paper's did. Brackets: bootstrap 95 %% confidence intervals "
        "(2,000 resamples, percentile method) of the mean and the median." % (
            e["samples_per_batch"], n_runs, e["threads"]),
        table(["object → mesh", "method", "runs", "reachable", "mean Q [95 % CI]",
               "median Q [95 % CI]", "wall s per run (median / max)", "mean exact Q"], rows),
        "Per object: " + "; ".join(lines) + ". Paper's times: ours \"below one minute\", "
        "sampling 85 s per batch.",
        "**Paper.** \"The best grasps of each batch were on average worse than the resulting "
        "grasps from our approach\"; ours \"stayed below one minute total execution time\", "
        "the sampling \"consumed 85s\" (we read both as per run; Fig. 10's values are not in "
        "the text).",
        fig("fig10", "Histograms of Q per object: ours (blue, reachable runs only) and the "
                     "best of each sampling batch (green); bins span each object's range."),
        DISCUSSION["E"],
    ])


def section_f(f, summary):
    rows, s = [], {}
    for k, o in enumerate(f["objects"]):
        st = o["starts"]
        th_ft = [p["fingertip"]["theta"] for p in st]
        th_ours = [p["ours"]["theta"] for p in st]
        dth = [b - a for a, b in zip(th_ft, th_ours)]
        q_ft = [p["fingertip"]["q"] for p in st if p["fingertip"]["reachable"]]
        q_ours = [p["ours"]["q"] for p in st if p["ours"]["reachable"]]
        both = [(p["fingertip"]["q"], p["ours"]["q"]) for p in st
                if p["fingertip"]["reachable"] and p["ours"]["reachable"]]
        dq = [b - a for a, b in both]
        s[o["object"]["paper_name"]] = {
            "median_theta_fingertip": med(th_ft), "median_theta_ours": med(th_ours),
            "theta_positive_pct": pct(x > 0 for x in dth),
            "median_q_reachable_fingertip": med(q_ft), "median_q_reachable_ours": med(q_ours),
            "pairs_both_reachable": len(both),
            "reachable_pct_fingertip": pct(p["fingertip"]["reachable"] for p in st),
            "reachable_pct_ours": pct(p["ours"]["reachable"] for p in st)}
        rows.append(["%s (%s)" % ("ABCD"[k], objname(o["object"])), len(st),
                     "%s / %s" % (f4(med(th_ft)), f4(med(th_ours))), f4(med(dth)),
                     "%d / %d / %d" % (sum(x > 0 for x in dth), sum(x == 0 for x in dth),
                                       sum(x < 0 for x in dth)),
                     "%d / %d" % (len(q_ft), len(q_ours)),
                     "%s / %s" % (f4(med(q_ft)), f4(med(q_ours))),
                     "%d: %s, %d / %d / %d" % (len(both), f4(med(dq)), sum(x > 0 for x in dq),
                                               sum(x == 0 for x in dq), sum(x < 0 for x in dq)),
                     sum(p["fingertip"]["missed_contacts"] > 0 for p in st)])
    summary["F"] = s
    return "\n\n".join([
        "## F. Heuristic initialisation (Sec. V-F, Fig. 11)",
        "**Setup.** r = 0.33, u = 4. The k-means heuristic (6 clusters of the top level's "
        "(midpoint, normal), the best grasp of each of the C(6,3) = 20 cluster triples) gives "
        "20 starts per object; each is refined by ours (adaptive η, the paper's soft penalty) "
        "and, separately, closed onto the input mesh by fingertip closing (each contact "
        "approaches along its inward normal from outside until it touches the input mesh). An "
        "unreachable grasp (R > r) is not an answer, so the two are compared on θ (Eq. 2: Q "
        "less the reach penalty, every start) and on Q of the reachable answers only.",
        table(["object", "starts", "median θ (1) / (2)", "median θ difference (2) − (1)",
               "θ difference > 0 / = 0 / < 0", "reachable answers (1) / (2)",
               "median Q of reachable (1) / (2)",
               "starts with both reachable: median Q difference, > 0 / = 0 / < 0",
               "starts with a missed fingertip"], rows),
        "**Paper.** \"Automatic fingertip closing generally produces grasps with lower "
        "quality\"; the per-start difference \"was positive\" \"in the majority of the cases\" "
        "(Fig. 11; no values in the text).",
        fig("fig11", "Left: Q of the reachable answers of fingertip closing (1) and ours (2) "
                     "from the same starts; right: the per-start difference in θ."),
        DISCUSSION["F"],
    ])


def section_g(g, summary):
    header = ["object → mesh"] + ["r = %g: reachable / force-closed / median Q / median R" % r
                                  for r in g["bounds"]]
    rows, s = [], {}
    for o in g["objects"]:
        row = [objname(o["object"])]
        for b in o["bounds"]:
            runs = b["runs"]
            q = [r["q"] for r in runs]
            row.append("%.0f %% / %.0f %% / %s / %.3f" % (
                pct(r["reachable"] for r in runs), pct(r["force_closed"] for r in runs),
                f4(med(q)), med([r["reachability"] for r in runs])))
            s.setdefault(o["object"]["paper_name"], {})[b["r"]] = {
                "reachable_pct": pct(r["reachable"] for r in runs), "median_q": med(q)}
        rows.append(row)
    crow = []
    for c in g["contacts"]:
        q = [r["q"] for r in c["runs"]]
        crow.append([c["contacts"], len(q), f4(med(q)), iqr(q),
                     "%.0f %%" % pct(r["reachable"] for r in c["runs"]),
                     "%.2f" % med([r["seconds"] for r in c["runs"]])])
        s.setdefault("contacts", {})[c["contacts"]] = med(q)
    summary["G"] = s
    n = len(g["objects"][0]["bounds"][0]["runs"])
    return "\n\n".join([
        "## G. Reachability bound and number of contacts (Sec. V-G, Fig. 12 and 13)",
        "**Setup.** Adaptive η, u = 4, random starts; r = 0.033, 0.066, 0.2, 0.33 on every "
        "object, %d runs each (the paper shows examples only). Fig. 12 draws, for each object "
        "and bound, the first run (by index) whose grasp is reachable and force-closed (else "
        "run 0) — typical, not the best: its final contacts and the midpoint of each contact "
        "after every move on every level." % n,
        table(header, rows),
        "**Fig. 13:** 3 vs. 4 contacts, %s, r = 0.33:" % objname(g["contacts_object"]),
        table(["contacts", "runs", "median Q", "IQR", "reachable", "median s/run"], crow),
        "**Paper.** Despite random initialisation the grasps \"comply to different "
        "reachability constraints\", often after heavily adjusting the contacts (Fig. 12, "
        "pictures); Fig. 13: \"grasp quality is improved the more contacts are available\" "
        "(no values in the text).",
        fig("fig12", "Examples per object (rows) and reachability bound (columns)."),
        fig("fig13", "Q with 3 and 4 contacts."),
        DISCUSSION["G"],
    ])


def i_median(xs):
    xs = [x for x in xs if x is not None]
    return med(xs) if xs else None


def i_pct(x):
    return "–" if x is None else "%.0f %%" % (100 * x)


def i_secs(x):
    if x is None:
        return "–"
    return "%.3f s" % x if x < 1 else "%.2f s" % x if x < 10 else "%.1f s" % x


def i_gap_cell(gaps):
    """Median gap of the seeds at a checkpoint; says so when some had no bound yet."""
    have = [g for g in gaps if g is not None]
    if not have:
        return "no bound yet"
    if len(have) < len(gaps):
        return "%s (%d / %d with a bound)" % (i_pct(med(have)), len(have), len(gaps))
    return i_pct(med(have))


def i_range_pct(xs):
    return "–".join(i_pct(v) for v in sorted({min(xs), max(xs)}))


def i_setting_name(st):
    return "%s r = %g %s" % (st["mesh"].replace(".obj", ""), st["r"], i_model(st["model"]))


def i_model(model):
    return {"m2 soft": "m = 2 soft", "m3 point": "m = 3 point"}.get(model, model)


def section_i(i, summary):
    cps = i["checkpoints"]
    budget = i["budget_seconds"]
    t = i["targets"]
    n_seeds = len(i["seeds"])
    rows, s = [], []
    bound_ok_by_mesh, gap_ok_by_mesh = {}, {}
    closed_times, open_gaps, met_gap, missed_gap = [], [], [], []
    looseness = []
    for st in i["settings"]:
        runs = st["runs"]
        mesh = st["mesh"].replace(".obj", "")
        bk = st["best_known"]
        bkq = bk["q"] if bk.get("available") else None
        first = [x["first_bound_seconds"] for x in runs]
        gaps = {c: [x["checkpoints"][k]["gap"] for x in runs] for k, c in enumerate(cps)}
        # Target (b) is read at the last checkpoint (the budget, in wall seconds from the call):
        # the search's own clock starts after its cluster tree, so it stops a little later.
        final = i_median(gaps[cps[-1]])
        closed = [x["closed_seconds"] for x in runs if x["exact"]]
        to20 = [x["time_to_gap"]["0.2"] for x in runs]
        bound_ok = max(first) <= t["first_bound_seconds"]
        gap_ok = final <= t["gap"]
        bound_ok_by_mesh.setdefault(mesh, []).append(bound_ok)
        gap_ok_by_mesh.setdefault(mesh, []).append(gap_ok)
        (met_gap if gap_ok else missed_gap).append((st, final))
        if len(closed) == len(runs):
            closed_times.append(med(closed))
        else:
            open_gaps.append(final)
        gbk = i_median([x["checkpoints"][-1].get("gap_best_known") for x in runs]) \
            if bkq is not None else None
        if gbk is not None:
            looseness.append((st, gbk, final))
        planner_q = med([x["known_q"] for x in runs])
        search_q = med([x["search_best_q"] for x in runs])
        end_q = med([x["incumbent"] for x in runs])
        improved = sum(x["search_best_q"] > x["known_q"] for x in runs)
        bound_1s = i_median([x["checkpoints"][cps.index(1)]["upper_bound"] for x in runs]) \
            if 1 in cps else None
        rows.append([
            mesh, "%g" % st["r"], i_model(st["model"]), f4(planner_q),
            "%s (%d / %d)" % (f4(end_q), improved, len(runs)),
            "%s (max %s; %.3f)" % (i_secs(med(first)), i_secs(max(first)),
                                   med([x["first_bound"] for x in runs]))]
            + [i_gap_cell(gaps[c]) for c in cps]
            + ["%.4f" % bound_1s if bound_1s is not None else "–",
               "%d / %d%s" % (len(closed), len(runs),
                              ", %s" % i_secs(med(closed)) if closed else ""),
               i_secs(i_median(to20)) if all(x is not None for x in to20) else
               ("%d / %d seeds" % (sum(x is not None for x in to20), len(runs))
                if any(x is not None for x in to20) else "no"),
               f4(bkq) if bkq is not None else "–",
               i_pct(gbk) if gbk is not None else "–",
               "yes" if bound_ok else "**no**",
               "yes" if gap_ok else "**no** (%s)" % i_pct(final)])
        s.append({"mesh": st["mesh"], "r": st["r"], "model": st["model"],
                  "first_bound_seconds_median": med(first), "first_bound_seconds_max": max(first),
                  "gap_median": {str(c): i_median(gaps[c]) for c in cps},
                  "gap_at_budget_median": final,
                  "closed": len(closed), "closed_seconds_median": med(closed) if closed else None,
                  "planner_q_median": planner_q, "search_best_q_median": search_q,
                  "end_q_median": end_q, "search_improved_seeds": improved,
                  "best_known_q": bkq, "gap_best_known_median": gbk,
                  "target_first_bound_met": bound_ok, "target_gap_met": gap_ok})
    mesh_bound = {m: all(v) for m, v in bound_ok_by_mesh.items()}
    mesh_gap = {m: all(v) for m, v in gap_ok_by_mesh.items()}
    summary["I"] = {"settings": s, "target_first_bound_met": all(mesh_bound.values()),
                    "target_gap_met": all(mesh_gap.values())}
    first_all = [x["first_bound_seconds"] for st in i["settings"] for x in st["runs"]]
    root = sorted({round(x["first_bound"], 4) for st in i["settings"] for x in st["runs"]})
    gap01 = [x["checkpoints"][0]["gap"] for st in i["settings"] for x in st["runs"]
             if x["checkpoints"][0]["gap"] is not None]
    header = (["mesh", "r", "contacts", "planner Q", "Q at the end (search found it)",
               "first bound: time (bound)"] + ["gap %g s" % c for c in cps]
              + ["bound at 1 s" if 1 in cps else "bound", "closed (exact)", "gap ≤ 20 % at",
                 "best-known Q (m = 3)", "gap vs best known at %g s" % cps[-1],
                 "bound ≤ %g s" % t["first_bound_seconds"],
                 "gap ≤ %.0f %% by %g s" % (100 * t["gap"], t["gap_seconds"])])
    p0 = i["settings"][0]["params"]
    loads = sorted((x["load_at_start"].split()[0] for st in i["settings"] for x in st["runs"]),
                   key=float)
    gap_text = ("met on %d of the %d settings (%s); **missed** on %d (%s)" % (
        len(met_gap), len(i["settings"]),
        "; ".join(i_setting_name(x) for x, _ in met_gap) or "none", len(missed_gap),
        "; ".join("%s: %s" % (i_setting_name(x), i_pct(g)) for x, g in missed_gap))
        if missed_gap else
        "met on all %d settings" % len(i["settings"]))
    per_mesh_gap = ", ".join("%s %s" % (m, "met" if ok else "**missed**")
                             for m, ok in mesh_gap.items())
    per_mesh_bound = ", ".join("%s %s" % (m, "met" if ok else "**missed**")
                               for m, ok in mesh_bound.items())
    loose = ""
    if looseness:
        gb = [g for _, g, _ in looseness]
        share = [f - g for _, g, f in looseness]
        loose = (" **Bound or answer?** For three point contacts, against the best-known Q of "
                 "`tests/data/best_known.json` (the best any of our searches found) the %g s "
                 "bound still leaves a median gap of %s (against %s with the run's own Q). So "
                 "the answer accounts for only %s percentage points of the gap (best-known Q "
                 "minus the answer's Q, over the bound; more if the optimum is above the "
                 "best-known Q); the other %s is the bound's looseness or grasps better than any "
                 "we know, and the certificate cannot tell which." % (
                     budget, i_range_pct(gb), i_range_pct([f for _, _, f in looseness]),
                     "–".join("%.0f" % v for v in sorted({100 * min(share), 100 * max(share)})),
                     i_range_pct(gb)))
    cost = ("Closing the gap (an exact certificate: the search emptied its queue, so the bound "
            "is the optimum) took a median of %s per setting where every seed closed (%d of "
            "%d settings)" % (
                "–".join(i_secs(x) for x in sorted({min(closed_times), max(closed_times)})),
                len(closed_times), len(i["settings"])) if closed_times else
            "No setting closed (an exact certificate) within %g s" % budget)
    if open_gaps:
        cost += ("; elsewhere a %g s budget leaves a median gap of %s (how long closing would "
                 "take there we did not measure)" % (
                     budget, "–".join(i_pct(x) for x in sorted({min(open_gaps),
                                                                max(open_gaps)}))))
    return "\n\n".join([
        "## I. Certified optimality gap against time (not in the paper; issue 12)",
        "**Setup.** For each mesh, r and contact model (two soft fingers, m = 2, γ = %g, the "
        "default; three point contacts, m = 3; μ = %g, k = %d, the service's other defaults: "
        "strict reach, one hierarchy per mesh of %d coarsening steps and %d top faces): one "
        "planner run (`SolveMultilevel`, seed s) whose Q seeds the incumbent when its answer is "
        "reachable, as the service does for `certify` (`server/plan_certification.cc`), then "
        "`CertifyOptimalityBound` on the input mesh (level 0) with a %g s wall budget, every "
        "progress report recorded (the bound is reported whenever it tightens). Seeds %s per "
        "setting, one certificate at a time on one core. Times are wall seconds from the call "
        "(its cluster tree included). The gap at time t is (bound − Q) / bound of the last "
        "report at or before t, Q the best reachable Q known then (the planner's or the "
        "search's own); the table gives medians over the seeds. Command: "
        "`build/bench/paper/paper_experiments --out DIR --only I`; started %s, finished %s, "
        "%.0f s; machine: %s, %d hardware threads, shared with another job (load average %s at "
        "the start, %s at the end; per run, the 1-minute load was %s)." % (
            p0["torsional_friction"], p0["mu"], p0["cone_edges"],
            i["settings"][0]["hierarchy"]["coarsening_steps_asked"], p0["top_faces"], budget,
            ", ".join(str(x) for x in i["seeds"]), i.get("started_utc", "?"),
            i.get("finished_utc", "?"), i.get("seconds", 0),
            i["machine"].get("cpu", "?") or "?", i["machine"].get("hardware_threads", 0),
            i.get("load_start", "?"), i.get("load_end", "?"),
            "–".join(sorted({loads[0], loads[-1]}, key=float))),
        "**Targets** (issue 12): (a) a sound bound in ≤ %g s per mesh (every seed of every "
        "setting); (b) a gap ≤ %.0f %% within %g s on every bundled mesh (the median over "
        "the seeds at %g s, wall time from the call; what it reaches if not)." % (
            t["first_bound_seconds"], 100 * t["gap"], t["gap_seconds"], cps[-1]),
        table(header, rows),
        "Columns: planner Q is the seeding run's Q when reachable (else 0); Q at the end is "
        "the best reachable Q known when the certificate stopped, and in brackets the seeds in "
        "which the certificate's search itself found a better grasp than the planner's; first "
        "bound: median "
        "(and slowest) time to the first report, with that bound; closed: seeds whose search "
        "finished (bound = optimum), median time; gap ≤ 20 %% at: median time the gap first "
        "reached 20 %% (or how many seeds did); gap vs best known: (bound − max(best-known "
        "Q, Q)) / bound at %g s." % cps[-1],
        "**Result.** (a) **%s** on every mesh (%s): the first report comes after %s–%s (the "
        "cluster tree), but it is the root node's bound (%s), sound and uninformative (a gap "
        "of %s–%s at %g s); the bound at 1 s in the table is the useful one. (b) %s; per "
        "mesh: %s.%s" % (
            "met" if all(mesh_bound.values()) else "missed", per_mesh_bound,
            i_secs(min(first_all)), i_secs(max(first_all)),
            ", ".join("%.4f" % x for x in root), i_pct(min(gap01)) if gap01 else "–",
            i_pct(max(gap01)) if gap01 else "–", cps[0], gap_text, per_mesh_gap, loose),
        fig("figI", "Median gap over %d seeds against wall time (log), per mesh and contact "
                    "model; dotted: the %.0f %% target and 1 s; o: closed (median time)." % (
                        n_seeds, 100 * t["gap"])),
        "**What a certificate costs, side by side.** %s, on one core, after a planner run of "
        "%s. The global branch-and-bound planners of Liu, Pan et al. (2019–20; \"New "
        "Formulation of Mixed-Integer Conic Programming for Globally Optimal Grasp "
        "Planning\", arXiv:1909.05430) report 20–180 minutes of computation per object on a "
        "desktop machine to certify an optimal gripper pose for the Q1 metric. The problems "
        "differ: theirs includes the gripper's kinematics (a pose that reaches the grasp "
        "points without collision) in a restricted search space; ours bounds contact-level "
        "grasps (m faces of the mesh, R ≤ r) with no hand model, so this is a difference in "
        "what is certified as much as in speed. We did not run their code, and the objects "
        "are not theirs." % (
            cost, "–".join(i_secs(x) for x in sorted({
                min(x["planner"]["seconds"] for st in i["settings"] for x in st["runs"]),
                max(x["planner"]["seconds"] for st in i["settings"] for x in st["runs"])}))),
        DISCUSSION["I"],
    ])


def h_method(setting, kind, **match):
    for m in setting["methods"]:
        if m["kind"] == kind and all(m["setting"].get(k) == v for k, v in match.items()):
            return m
    return None


def section_h(h, summary):
    t = h["targets"]
    ref, small, large, within = (t["sampling_reference"], t["budget_small"], t["budget_large"],
                                 t["within_best_known"])
    key_rows, full_rows, s = [], [], []
    met_i, met_ii, ii_known, bound_missed = [], [], [], []
    for st in h["settings"]:
        bk = st["best_known"]
        bkq = bk["q"] if bk.get("available") else None
        samp = h_method(st, "sampling", samples=ref)
        bs = h_method(st, "budget", budget_seconds=small)
        bl = h_method(st, "budget", budget_seconds=large)
        qs = [x["q"] for x in samp["runs"]]
        qb = [x["q"] for x in bs["runs"]]
        ql = [x["q"] for x in bl["runs"]]
        all_reach = all(x["reachable"] for x in bs["runs"])
        ok_i = med(qb) >= med(qs) and all_reach
        met_i.append(ok_i)
        ok_ii = None if bkq is None else med(ql) >= (1 - within) * bkq
        # The best Q any method found here is a lower bound of the best-known Q: a 1 s median
        # more than 2 % below it misses target (ii) whatever the best-known Q turns out to be.
        seen = max(x["q"] for m in st["methods"] for x in m["runs"])
        lower = max(seen, bkq or 0)
        missed_anyway = med(ql) < (1 - within) * lower
        if ok_ii is not None:
            met_ii.append(ok_ii)
        ii_known.append(ok_ii is not None)
        mesh = st["mesh"].replace(".obj", "")
        key_rows.append([
            mesh, "%g" % st["r"], f4(bkq) if bkq is not None else "not available",
            with_ci(med(qs), bootstrap_median_ci(qs)), with_ci(med(qb), bootstrap_median_ci(qb)),
            "%d / %d" % (sum(x["reachable"] for x in bs["runs"]), len(bs["runs"])),
            with_ci(med(ql), bootstrap_median_ci(ql)),
            "%.1f %%" % (100 * med(ql) / bkq) if bkq else "–",
            "%.4f (%.1f %%)" % (seen, 100 * med(ql) / seen),
            "yes" if ok_i else "**no**",
            ("yes" if ok_ii else "**no**") if ok_ii is not None else
            ("**no** (below H's best)" if missed_anyway else "unknown")])
        bound_missed.append(missed_anyway and ok_ii is None)
        entry = {"mesh": st["mesh"], "r": st["r"], "best_known_q": bkq,
                 "best_known_recomputed_q": bk.get("q_recomputed"), "methods": {}}
        for m in st["methods"]:
            q = [x["q"] for x in m["runs"]]
            secs = [x["seconds"] for x in m["runs"]]
            ci = bootstrap_median_ci(q)
            entry["methods"][m["method"]] = {
                "seeds": len(q), "median_q": med(q), "median_q_ci95": ci,
                "median_seconds": med(secs),
                "reachable": sum(x["reachable"] for x in m["runs"]),
                "best_q": max(q)}
            full_rows.append([mesh, "%g" % st["r"], m["method"], m["workers"], len(q),
                              with_ci(med(q), ci), "%.3f" % med(secs),
                              "%d / %d" % (sum(x["reachable"] for x in m["runs"]), len(q)),
                              "%.4f" % max(q),
                              "%.1f %%" % (100 * med(q) / bkq) if bkq else "–",
                              "%.0f" % med([x["runs"] for x in m["runs"]]),
                              "%.0f" % med([x["evaluations"] for x in m["runs"]])])
        s.append(entry)
    summary["H"] = {"settings": s, "target_i_met": all(met_i),
                    "target_ii_met": all(met_ii) if met_ii and all(ii_known) else None}
    n_set = len(h["settings"])
    if not any(ii_known):
        ii_text = "**best-known Q not available** (%s), so target (ii) is not evaluated" % (
            h["settings"][0]["best_known"].get("why", "?"))
    else:
        ii_text = "target (ii) is met on %d of the %d settings with a best-known Q%s" % (
            sum(met_ii), len(met_ii),
            "" if all(ii_known) else " (best-known Q not available for the other %d)" % (
                n_set - sum(ii_known)))
    if sum(bound_missed):
        ii_text += ("; where no best-known Q is available, the 1 s median is more than %.0f %% "
                    "below the best Q that H itself found (a lower bound of the best-known Q) "
                    "on %d settings, so (ii) is missed there too" % (within * 100,
                                                                    sum(bound_missed)))
    bkf = h["best_known_file"]
    seeds = sorted({(m["method"], len(m["runs"])) for st in h["settings"]
                    for m in st["methods"]}, key=lambda x: x[0])
    fewer = sorted({"%s: %d" % (mm, n) for mm, n in seeds if n != h["seeds"]})
    exceed = ["%s r=%g %s %.4f > %.4f" % (e["mesh"].replace(".obj", ""), e["r"], mm, v["best_q"],
                                           e["best_known_q"])
              for e in s if e["best_known_q"] for mm, v in e["methods"].items()
              if v["best_q"] > e["best_known_q"] * (1 + 1e-6)]  # H's JSON has 7 digits
    return "\n\n".join([
        "## H. Quality against time (not in the paper; issue 11)",
        "**Setup.** The service's defaults (`SolverParameters{}`: strict reach — the answer is "
        "the best evaluated grasp with R ≤ r —, automatic moves, η = 1 adaptive, μ = 1, "
        "α = 4, m = 3), not the paper's parameters; one hierarchy per mesh, built once and "
        "cached (4 coarsening steps, 100 top faces); meshes %s; r = %s; %d seeds per method "
        "(the same seeds for every method)%s. Methods: best of N reachable random grasps "
        "(N = %s), single multilevel runs (η = %s), 8 random restarts on %d workers, and "
        "budget planning (`PlanWithinBudget`) with %s s wall budgets on %d workers. Timing: "
        "single-thread methods (sampling, single runs) ran two seeds at a time, one per core, "
        "each timing itself; restarts and budgets (which use both workers) ran alone. "
        "Brackets: bootstrap 95 %% intervals of the median (2,000 resamples). Best-known Qs: "
        "`tests/data/best_known.json`%s, matched on mesh file and r and re-evaluated on our "
        "hierarchy's input mesh." % (
            ", ".join("`%s`" % m for m in sorted({st["mesh"] for st in h["settings"]},
                                                 key=[st["mesh"] for st in h["settings"]].index)),
            " and ".join("%g" % r for r in h["bounds"]), h["seeds"],
            " except %s" % ", ".join(fewer) if fewer else "",
            ", ".join("{:,}".format(m["setting"]["samples"]) for m in h["settings"][0]["methods"]
                      if m["kind"] == "sampling"),
            ", ".join(str(m["setting"]["eta"]) for m in h["settings"][0]["methods"]
                      if m["kind"] == "run"), h["threads"],
            " and ".join("%g" % m["setting"]["budget_seconds"] for m in h["settings"][0]["methods"]
                         if m["kind"] == "budget"), h["threads"],
            " (made by `%s`)" % bkf["command"] if bkf.get("available") else
            " — **not available** in this tree"),
        "**Targets** (issue 11): (i) with a %g s budget the median Q is at least the median of "
        "best-of-%s sampling on every mesh and r, and every returned grasp is reachable; (ii) "
        "with a %g s budget the median Q is within %.0f %% of the best-known Q." % (
            small, "{:,}".format(ref), large, within * 100),
        table(["mesh", "r", "best-known Q", "best of %s: median Q" % "{:,}".format(ref),
               "budget %g s: median Q" % small, "reachable", "budget %g s: median Q" % large,
               "of best known", "best Q found in H (1 s median of it)", "(i)", "(ii)"],
              key_rows),
        "**Result.** Target (i) is **%s** (%d of %d settings); %s.%s" % (
            "met" if all(met_i) else "not met", sum(met_i), len(met_i), ii_text,
            " Answers above the best-known Q: %s." % "; ".join(exceed) if exceed else ""),
        "**Every method** (workers: threads it used; runs: multilevel runs behind one answer, "
        "median; evaluations: exact Q computations per answer, median):",
        table(["mesh", "r", "method", "workers", "seeds", "median Q [95 % CI]", "median s",
               "reachable", "best Q", "of best known", "runs", "evaluations"], full_rows),
    ] + [fig(FIGURES_H[r], "Median Q against median wall seconds per answer, r = %g; error "
                           "bars: bootstrap 95 %% CI of the median; dashed: best-known Q." % r)
         for r in h["bounds"] if r in FIGURES_H] + [DISCUSSION["H"]])


# One or two sentences per experiment on where and why our numbers differ from the paper's,
# written after reading the full run's numbers (bench/paper/results/); quick runs print a
# pointer instead.
DISCUSSION = {
    "A": "**Where and why ours differ.** Our reachable shares are lower and noisier than the "
         "paper's (down to 36 % on the bunny at u = 1 against its \"at least 73 %\", and no "
         "consistent peak at u = 6–8). The table above says where the grasps are lost, and "
         "`paper_experiments --diagnose-fig4` (bench/paper/README.md, output quoted there) says "
         "why. At u = 1 every bunny run ends its top-level climb reachable (100 %), but after "
         "the extension onto the input mesh only 35 % are: from 100 faces straight onto 69,451 "
         "(694×; the paper's bunny has 52,000) Eq. 5 sends each contact to the face of most "
         "similar (own-normalised midpoint, normal), on a fine scan often far from the coarse "
         "face (median largest shift 0.13; the object fits the unit ball), and level 0's "
         "1st-order climb does not walk back: the soft penalty of Eq. 2 loses to the noisy Q "
         "of neighbouring faces and the climb stops after a median of 1 move, with all 64 "
         "unreachable runs on 4 grasps at R = 0.547 (random top-level starts fall into few "
         "basins, so the share moves in big steps). The diagnosis shows each factor alone: "
         "with the top level at u = 2's 2,635 faces the shift is 0.04 and 96 % are reachable; "
         "with α = 100 level 0's climb repairs the same grasps in ~13 moves (100 %, median Q "
         "0.2157 against 0.2144); strict reach, the service's default, returns a reachable "
         "grasp in 100 % of the runs. So it is the method as the paper specifies it on a "
         "finer mesh, not a code defect. For u ≥ 2 no answer exceeds 1.03 r: the rest sit on "
         "the bound (a grasp a hair beyond r with a higher Q wins under the soft penalty); "
         "counting R ≤ 1.01 r the shares are 100 % on plane and dinopet, 87–100 % on the bunny "
         "and 88–100 % on homer for u ≥ 2. The quality trend agrees with the paper's text: "
         "hill climbing on the input mesh alone (u = 0) often ends in grasps that are not "
         "force-closed (only 32–62 % are force-closed; median Q of reachable grasps 0–0.12) and "
         "one coarsening step already lifts the median to 0.19–0.24; beyond u = 1 the median "
         "and spread change little and not monotonically on our meshes (the bunny's spread is "
         "smallest at u = 10), where the paper reports a steady gain.",
    "B": "**Where and why ours differ.** The pattern is the paper's: a random start on the "
         "input mesh needs by far the most steps (ours: 7.9 on average, 27 at most; paper 10.6 "
         "and 38), the first coarsening step removes most of that, the top level (100 faces, "
         "random start) needs about 3.3–4.1 steps in every row (paper 3.4) and the levels in "
         "between 1.5–3.3 (paper 2.1–3.4). Refining onto the input mesh costs about what the "
         "paper reports (2.4–2.6 average steps for u ≥ 3, paper 2.6–3.0; 4.3 vs. 4.7 after a "
         "single coarsening step), except after two steps (4.2 vs. 3.3): our bunny has 69k "
         "faces, not 52k, so the jump from the coarse level is larger. Neighbour counts: a mean "
         "of 11.7–12.6 vertex-sharing neighbours on every level, flat as the paper says (the "
         "paper does not say whether its neighbours share a vertex or an edge; with edges every "
         "face would have exactly 3).",
    "C": "**Where and why ours differ.** We do not see the paper's trend: the spread of Q "
         "(std 0.051–0.063, IQR in the table) is about the same on all four meshes and "
         "smallest on the bunny, the most complex by face count; only homer, the most "
         "intricate shape (arms, fingers, head), has a clearly lower median and the widest "
         "spread. At r = 1.0 reachability never binds, so this is the pure hill-climbing "
         "landscape of Q on each object; our stand-ins for plane and dinopet are not the paper's "
         "objects, which may be all of the difference.",
    "D": "**Where and why ours differ.** Larger neighbourhoods behave as the paper says in "
         "direction — higher median Q (0.046 at η = 1 and adaptive, 0.052 at η = 2, 0.060 at "
         "η = 3; the two η = 4 runs both ended at 0.054), a narrower spread and fewer steps "
         "(16.9 → 11.0 over all levels) — but the 1st order left only 6 % of our grasps "
         "unstable, not \"many\", and the cost is not \"not dramatically\" higher: with "
         "vertex-sharing neighbours (SPEC.md) |N^η| grows quickly and a step's product is cubic "
         "in it, so the candidates per run go from 4.7·10⁴ (η = 1) to 9.7·10⁷ (η = 4) and exact "
         "Q computations from ~1,700 to ~1.2 million, 30× the paper's \"less than 40.000\" "
         "(η ≤ 2 stay below it, η = 3 needs ~70,000). If the paper's neighbours share an edge, "
         "its N^4 is far smaller, which would explain the gap. η = 3 and 4 rest on 4 and 2 runs "
         "only (one η = 4 run takes one to two minutes here, with the machine's load).",
    "E": "**Where and why ours differ.** On three of the four objects the paper's finding "
         "holds: ours has the higher median Q on the bunny (0.0447 against 0.0436, the "
         "intervals apart; the means' intervals overlap; ours wins 56 % of the pairs), dinopet (0.0614 against "
         "0.0405 for the 68 reachable runs, each of which beats every batch) and homer (0.0619 against 0.0522, "
         "96 %). On the plane's stand-in the sampling baseline wins (0.0515 against 0.0463, "
         "ours beats a batch in 15 % of the pairs): the fandisk's reachable grasps at "
         "r = 0.133 lie on a few flat panels with few distinct normals, so 50,000 samples "
         "cover the good ones densely, while our runs fall into a few local optima (Q 0.0463 "
         "in 40 runs, 0.0517 in 26, 0.0455 in 22). Reachability: every bunny and homer run is "
         "reachable, 97 % on the plane and only 68 % on dinopet, whose unreachable answers "
         "sit on the bound (R = 0.1334 against r = 0.133; the soft penalty, as in A). Time: a run of ours "
         "takes 0.04–0.07 s (median wall) and a sampling batch 1.2–2.2 s in this run (the "
         "machine was shared, see Run). The paper's \"below one minute\" and 85 s are far "
         "slower: our Q evaluator is ~130× faster than qhull (bench/README.md) and bounds skip "
         "most hulls, while most of the baseline's time here goes into the 4.6–12 million "
         "random grasps per batch that it draws and rejects as unreachable. Ours computes "
         "~500–1,350 exact Q per run, far below the paper's \"less than 40.000\".",
    "F": "**Where and why ours differ.** The paper's finding holds on every object and "
         "on both fair measures: from the same k-means start ours has the higher θ in all 80 "
         "starts, and in every one of the 41 starts where both answers are reachable ours "
         "has the higher Q. Fingertip closing keeps the touched face and optimises nothing, so "
         "its answers are reachable no more often than ours (7, 18, 9 and 13 of 20 against 8, "
         "18, 10 and 20; the median Q of the bunny's 7 is 0: not force-closed); ours that are "
         "not reachable end a hair beyond r = 0.33 (R ≤ 0.344; the soft penalty, as in A). Counting unreachable grasps "
         "as answers (the earlier version of this table) flattered fingertip closing on the "
         "bunny. The paper gives no numbers, so only the direction can be compared.",
    "H": "**Discussion.** This section comes from `paper_experiments --only H`, run on its own "
         "on 2026-12-22 from 16:37 to 16:47 UTC at load ~2 (567 s), after the polish's one-contact "
         "moves and the evaluation cap inside scans; the other sections are from the run described "
         "above. Target (i) holds everywhere with room (the nearest: the fandisk at r = 0.5, "
         "0.2211 against 0.2001), and all 320 budget answers (both budgets) are reachable. "
         "Target (ii) is met on 5 of the 8 settings and missed on 3. Homer at r = 0.133 misses "
         "by a hair: 0.0656, 97.9 % of 0.0670, which some seeds' 1 s budgets find. The bunny at "
         "r = 0.5 reaches 0.2885 (95.8 %) in every seed, already within 0.25 s: the polish's "
         "one-contact moves on level 0 lift the runs' 0.2804 to it, but 0.2950 and above come "
         "from η = 3 climbs that 1 s does not afford (one η = 3 run: 0.2884 in ~7 s). Homer at "
         "r = 0.5 reaches 0.2597 (89.5 %): its best-known 0.2900 was found on another "
         "hierarchy (CGAL's levels), and the longest searches on today's levels reach 0.2821. "
         "The fandisk at r = 0.5 finds its best-known 0.2662 in every seed within 1 s, but "
         "not within 0.25 s (0.2211, the coarse starts' basin). Sampling improves slowly with "
         "N; a single η = 1 run costs 0.03–0.08 s.",
    "I": "**Discussion.** The certificate closes only for two soft fingers at r = 0.133: "
         "on the fandisk, spot and homer every seed ends with the optimum proved (in a median "
         "of 5.3, 1.2 and 7.3 s), and on the bunny it ends at 24–27 %, the nearest miss. On the "
         "fandisk two of the three planner runs returned a reachable grasp that is not "
         "force-closed (Q 0) and the certificate found and proved the optimum, 0.0436, all the "
         "same. Two soft fingers at "
         "r = 0.5 reach 34–58 %, still falling at 10 s (the curves above); three point "
         "contacts reach 60–87 % and move little after the first second (3–22 percentage "
         "points between 1 and 10 s). What limits it is what bench/README.md (\"Certified "
         "optimality bound\") measured while tuning the bound: one direction per node with "
         "each contact maximised on its own is only tight once clusters are about 0.01 across, "
         "and at r = 0.5 there are millions of such triples that reachability does not "
         "prune; the 10 s bound for point contacts is 2–5× the best-known Q. For "
         "three point contacts the gap is almost all bound: the answers' shortfall from the "
         "best-known Q is 1–8 points of it. The search is still useful as a planner: its own best grasp beat "
         "the seeding run in 39 of the 48 runs (e.g. spot, m = 3, r = 0.133: 0.0550 against "
         "0.0207). Target (a) is met with room to spare but says little: the first report is "
         "the root's bound, about √2, after the cluster tree (0.1 s on the bunny's 69,451 "
         "faces, ≤ 0.025 s elsewhere). The seeds agree within about 3 percentage points at 10 s "
         "except where the planner's Q differs by seed (bunny, m = 3, r = 0.5: 66–75 %). The "
         "one-seed table in bench/README.md, measured at load 3–5, agrees within 0.02 in "
         "the 10 s bound. Load: another job shared the machine (1-minute load ~2, see Setup); the "
         "search uses one core, so its wall budget bought about one core's time, but wall "
         "times are noisy.",
    "G": "**Where and why ours differ.** As in the paper's pictures, the contacts move a long "
         "way from the random start and every final grasp respects the bound closely: over all "
         "objects and bounds the median R is 0.89–1.00 r and no grasp exceeds 1.042 r. Counted "
         "strictly (R ≤ r), the share of reachable grasps is 18–100 %, since Eq. 2's penalty is "
         "soft and most optima sit on the bound (as in A). At r = 0.033 the small bound "
         "often leaves no force-closed grasp at all (0 % on the plane's flat panels, 22 % on "
         "dinopet): three contacts that close together cannot resist torques on a nearly flat "
         "patch; the paper shows only successful examples. Fig. 13 agrees with the paper: 4 "
         "contacts give a higher median Q (0.228 vs. 0.145), at ~40× the time per run (the "
         "neighbourhood product has |N|⁴ grasps).",
}


SECTIONS = {"A": section_a, "B": section_b, "C": section_c, "D": section_d, "E": section_e,
            "F": section_f, "G": section_g, "H": section_h, "I": section_i}
# The note the heading gets when I ran apart from the rest (recognised, and replaced, when the
# heading of an existing RESULTS.md is kept).
I_APART = "**Experiment I ran on its own**"


def existing_parts(out):
    """The existing OUT/RESULTS.md split into its heading part and its sections by letter, and
    the existing summary.json (--keep-missing)."""
    path = os.path.join(out, "RESULTS.md")
    if not os.path.isfile(path):
        sys.exit("render_results.py: --keep-missing needs an existing %s" % path)
    with open(path) as fh:
        text = fh.read()
    starts = [(m.start(), m.group(1)) for m in re.finditer(r"^## ([A-Z])\. ", text, re.M)]
    head = text[:starts[0][0]] if starts else text
    sections = {}
    for k, (pos, letter) in enumerate(starts):
        end = starts[k + 1][0] if k + 1 < len(starts) else len(text)
        sections[letter] = text[pos:end].strip("\n")
    paragraphs = [x for x in head.strip("\n").split("\n\n") if not x.startswith(I_APART)]
    summary_path = os.path.join(out, "summary.json")
    old_summary = json.load(open(summary_path)) if os.path.isfile(summary_path) else {}
    return paragraphs, sections, old_summary


def main():
    args = [a for a in sys.argv[1:] if a != "--keep-missing"]
    keep_missing = len(args) != len(sys.argv) - 1
    if len(args) not in (1, 2):
        sys.exit(__doc__)
    out = args[0]
    raw = args[1] if len(args) == 2 else os.path.join(out, "raw")
    meta = load(raw, "meta")
    info_path = os.path.join(raw, "run_info.json")
    info = json.load(open(info_path)) if os.path.isfile(info_path) else {}
    if meta["quick"]:
        for k in DISCUSSION:
            DISCUSSION[k] = ("*Where and why ours differ: see the full run's "
                             "`bench/paper/results/RESULTS.md`; quick numbers are not comparable.*")
    summary = {}
    kept_head, kept, old_summary = existing_parts(out) if keep_missing else (None, {}, {})
    sections = []
    for e, render in SECTIONS.items():
        if keep_missing and not os.path.isfile(os.path.join(raw, e + ".json")):
            if e not in kept:
                sys.exit("render_results.py: no %s.json in %s and no section %s in the existing "
                         "RESULTS.md" % (e, raw, e))
            sections.append(kept[e])
            if e in old_summary:
                summary[e] = old_summary[e]
            continue
        sections.append(render(load(raw, e), summary))
    if keep_missing and not os.path.isfile(os.path.join(raw, "A.json")):
        head = kept_head + i_apart(raw, meta)
        write(out, head, sections, summary)
        return
    secs = meta.get("experiment_seconds", {})
    why = {"bunny": "the paper's own model (another scan resolution)",
           "plane": "man-made, large flat panels and sharp edges, like an aeroplane model",
           "dinopet": "a toy animal with legs, ears and horns: the concave one",
           "homer": "the paper's own model (another resolution)"}
    faces = {o["object"]["paper_name"]: o["object"]["faces"] for o in load(raw, "A")["objects"]}
    mapping = table(["paper object (faces)", "played by", "faces", "why"], [
        ["%s (%s)" % (o["paper_name"], "{:,}".format(o["paper_faces"])), "`%s`" % o["mesh"],
         "{:,}".format(faces.get(o["paper_name"], 0)),
         "quick mode: spot simplified to 1,500 faces" if meta["quick"] else why[o["paper_name"]]]
        for o in meta["objects"]])
    head = [
        "# Sec. V of Hang et al. 2014, re-run",
        "Generated by `bench/paper/run.sh%s` (`render_results.py`); do not edit by hand. "
        "Every number below is from that run; the paper's are quoted from its text and its "
        "Fig. 6 table (our copy of the paper has no figure images, so nothing is read off a "
        "plot)." % (" --quick" if meta["quick"] else ""),
    ]
    if meta["quick"]:
        head.append("**Quick mode** (CI): spot simplified to 1,500 faces plays bunny and "
                    "plane, a few starts per setting. "
                    "The numbers only show that the pipeline works; see "
                    "`bench/paper/results/RESULTS.md` for the full run.")
    if meta.get("max_starts"):
        head.append("**Reduced run:** every run count capped at %d." % meta["max_starts"])
    # How a run departed from the harness's own protocol (written into meta.json by hand when a
    # run had to be split or cut, so that RESULTS.md says so).
    for note in meta.get("protocol_notes", []):
        head.append("**Protocol note.** " + note)
    head += [
        "**Run.** Started %s, harness finished %s; harness wall time %.0f s (first start to "
        "last finish), of which the experiments as reported took %.0f s (%s); plots %s s%s. "
        "Machine: %s, %d hardware threads, "
        "shared with other jobs (load average %s at the start, %s at the end), so wall times "
        "are noisy; %d solver runs at a time. Base seed %d: a re-run reproduces every number "
        "but the wall times." % (
            meta["started_utc"], meta.get("finished_utc", "?"), meta.get("total_seconds", 0),
            sum(secs.values()), ", ".join("%s %.0f s" % kv for kv in secs.items()),
            info.get("plot_seconds", "?"),
            ", run.sh in all %s s" % info["total_seconds"]
            if isinstance(info.get("total_seconds"), (int, float)) else "",
            info.get("machine", "?"), meta["hardware_threads"], info.get("load_start", "?"),
            info.get("load_end", "?"), meta["threads"], meta["seed"]),
        "**Common settings** (Sec. V): μ = 1, k = 8 cone edges, α = 4, m = 3, top level 100 "
        "faces, 4 coarsening steps, random top-level starts, unless a section says otherwise; "
        "Q, R and r in the normalised frame (the object fits the unit ball; SPEC.md). "
        "Reachable means R ≤ r.",
        "**Objects.** The paper's plane and dinopet are not available; these bundled meshes "
        "stand in for them:",
        mapping,
        "**Reproduce:** `bench/paper/run.sh --out DIR` (full) or `bench/paper/run.sh --quick "
        "--out DIR` (CI, ctest `paper_experiments_quick`); the harness binary is "
        "`$PAPER_EXPERIMENTS` or `build/bench/paper/paper_experiments`.",
    ]
    head += i_apart(raw, meta)
    write(out, head, sections, summary)


def i_apart(raw, meta):
    """A note for the heading when I.json is from another invocation than meta.json's."""
    path = os.path.join(raw, "I.json")
    if not os.path.isfile(path):
        return []
    i = load(raw, "I")
    start, end = meta.get("started_utc", ""), meta.get("finished_utc", "")
    if start <= i.get("started_utc", "") <= end:
        return []
    return ["%s (`paper_experiments --only I`, %s to %s%s); every other section is from the "
            "run described above. Section I gives its own machine load." % (
                I_APART, i.get("started_utc", "?"), i.get("finished_utc", "?"),
                ", quick mode" if i.get("quick") else "")]


def write(out, head, sections, summary):
    text = "\n\n".join(head + sections) + "\n"
    with open(os.path.join(out, "RESULTS.md"), "w") as fh:
        fh.write(text)
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1, default=float)
        fh.write("\n")


if __name__ == "__main__":
    main()
