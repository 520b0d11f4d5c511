#!/usr/bin/env python3
"""Uploads a mesh to graspd, plans a grasp and prints every level as it is refined.

    plan_grasp.py [--server HOST:PORT] MESH [--r R] [--reach strict|paper] [--seed S]
                  [--restarts N] [--budget SECONDS] [--budget-evals N]

Q, R, r and theta are in the mesh's normalised frame (the mesh fits the unit ball). A grasp is
"reachable" when R <= r. --reach strict (the server's default) returns the best reachable
grasp found on level 0, paper the hill climb's end as it is; a warning from the server (e.g.
that no reachable grasp was found) goes to stderr.

With --budget (wall time) and/or --budget-evals (exact Q evaluations; the same seed then gives
the same answer) the server runs as many runs as the budget buys instead of --restarts: the
example prints one line per new best grasp instead of the levels, then what the budget bought.
"""

import argparse
import os
import sys

from graspd_client import GraspdClient, GraspdError, init_name


def grasp_summary(grasp):
    reach = "reachable" if grasp.reachable else "unreachable"
    closed = "force-closed" if grasp.force_closed else "not force-closed"
    return (f"Q {grasp.q:.6f}  R {grasp.reachability:.4f}  theta {grasp.theta:+.6f}  "
            f"{reach}  {closed}")


def print_level(update):
    faces = " ".join(str(face) for face in update.grasp.faces)
    print(f"run {update.run} level {update.level}/{update.num_levels - 1}  "
          f"faces {update.level_faces:7d}  grasp [{faces}]  {grasp_summary(update.grasp)}",
          flush=True)


def print_best(update):
    faces = " ".join(str(face) for face in update.grasp.faces)
    print(f"new best: run {update.run} start {init_name(update.start)}  grasp [{faces}]  "
          f"{grasp_summary(update.grasp)}  at {update.elapsed_seconds:.3f} s, "
          f"{update.evaluations} evaluations", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default=os.environ.get("GRASPD_SERVER", "127.0.0.1:50051"),
                        help="graspd address (default: $GRASPD_SERVER or 127.0.0.1:50051)")
    parser.add_argument("mesh", metavar="MESH", help="mesh file (OBJ, PLY, STL, OFF, glTF, GLB)")
    parser.add_argument("--r", type=float, help="reachability bound, normalised units")
    parser.add_argument("--reach", type=str.lower, choices=("strict", "paper"),
                        help="what a run returns: strict (the server's default: the best "
                        "grasp with R <= r) or paper (the hill climb's end)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--restarts", type=int, default=1, help="random starts (default 1)")
    parser.add_argument("--budget", type=float, metavar="SECONDS",
                        help="plan within this wall time instead of --restarts runs")
    parser.add_argument("--budget-evals", type=int, metavar="N",
                        help="plan within N exact Q evaluations instead of --restarts runs")
    args = parser.parse_args()
    with_budget = args.budget is not None or args.budget_evals is not None

    parameters = {} if args.r is None else {"reach_bound": args.r}
    if args.reach is not None:
        parameters["reach_mode"] = args.reach
    try:
        with GraspdClient(args.server, timeout=300) as client:
            upload = client.upload_file(args.mesh)
            print(f"mesh {args.mesh}: id {upload.mesh_id}, {upload.stats.faces} faces, "
                  f"{upload.stats.vertices} vertices"
                  f"{' (already on the server)' if upload.already_present else ''}", flush=True)
            # The deadline must outlast a time budget, or the call fails instead of answering.
            outcome = client.plan(upload.mesh_id, parameters=parameters, restarts=args.restarts,
                                  seed=args.seed, on_level=None if with_budget else print_level,
                                  budget_seconds=args.budget, budget_evaluations=args.budget_evals,
                                  on_best=print_best,
                                  timeout=max(300.0, (args.budget or 0) + 60))
    except GraspdError as error:
        sys.exit(f"plan_grasp.py: {error.code}: {error.message}")
    except OSError as error:
        sys.exit(f"plan_grasp.py: {error}")

    result = outcome.result
    if result.HasField("budget"):
        budget = result.budget
        print(f"budget: {budget.runs} runs ({budget.discarded_runs} discarded), "
              f"{budget.evaluations} evaluations ({budget.coarse_evaluations} coarse), "
              f"{budget.seconds:.3f} s", flush=True)
    faces = " ".join(str(face) for face in result.best.faces)
    print(f"best run {result.best_run}: faces {faces}  {grasp_summary(result.best)}  "
          f"(build {result.build_seconds:.3f} s, solve {result.solve_seconds:.3f} s)",
          flush=True)
    if result.warning:
        print(f"plan_grasp.py: warning: {result.warning}", file=sys.stderr, flush=True)
    for point, normal in zip(result.best.contacts_original, result.best.normals):
        print(f"  contact ({point.x:.6g}, {point.y:.6g}, {point.z:.6g}) file units, "
              f"inward normal ({normal.x:.4f}, {normal.y:.4f}, {normal.z:.4f})")


if __name__ == "__main__":
    main()
