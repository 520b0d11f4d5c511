"""End-to-end tests of graspd_client against the real graspd at $GRASPD_SERVER.

Run through tests/clients/with_server.sh with the python of a virtual environment the package
is installed in (tests/clients/python.cmake); works from the source tree too, with the CMake
build's stubs and client/python on PYTHONPATH.
"""

import hashlib
import os
import pathlib
import re
import subprocess
import sys
import time
import unittest
import uuid

from graspd_client import GraspdClient, GraspdError, graspd_pb2, init_name

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
MESHES = REPOSITORY / "tests" / "data" / "meshes"
SPOT = MESHES / "spot.obj"
COARSE_BEST = graspd_pb2.INIT_METHOD_COARSE_BEST
RANDOM = graspd_pb2.INIT_METHOD_RANDOM


def unique_mesh(path):
    """The file's bytes plus a unique OBJ comment: a mesh the server has never seen."""
    return path.read_bytes() + f"# {uuid.uuid4()}\n".encode()


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.client = GraspdClient(os.environ["GRASPD_SERVER"], timeout=120)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    def test_health_is_serving(self):
        self.assertEqual(self.client.health(), "SERVING")

    def test_channel_options_reach_the_channel(self):
        # A round_robin target listing the server twice plans as usual; a tiny receive limit
        # (after the client's own) makes the plan's messages too large: the options arrive.
        server = os.environ["GRASPD_SERVER"]
        with GraspdClient(f"ipv4:{server},{server}", timeout=120,
                          channel_options=[("grpc.lb_policy_name", "round_robin")]) as client:
            outcome = client.plan(SPOT, parameters={"reach_bound": 0.3}, seed=1)
        self.assertTrue(outcome.result.best.force_closed)
        with GraspdClient(server, timeout=120,
                          channel_options=[("grpc.max_receive_message_length", 16)]) as client:
            with self.assertRaises(GraspdError) as raised:
                client.plan(SPOT, parameters={"reach_bound": 0.3}, seed=1)
        self.assertEqual(raised.exception.code, "RESOURCE_EXHAUSTED")

    def test_upload_returns_sha256_and_same_id_again(self):
        data = unique_mesh(MESHES / "cube.obj")
        first = self.client.upload_bytes(data, file_name="cube.obj")
        self.assertEqual(first.mesh_id, hashlib.sha256(data).hexdigest())
        self.assertFalse(first.already_present)
        self.assertEqual(first.stats.faces, 12)
        self.assertEqual(first.stats.vertices, 8)
        self.assertEqual(first.stats.bytes, len(data))
        self.assertTrue(first.stats.closed)

        second = self.client.upload_bytes(data, file_name="cube.obj")
        self.assertEqual(second.mesh_id, first.mesh_id)
        self.assertTrue(second.already_present)
        self.assertEqual(self.client.get_mesh(first.mesh_id).stats, first.stats)

    def test_upload_file_in_chunks(self):
        # Spot is 330 KB: six 64 KiB chunks.
        upload = self.client.upload_file(str(SPOT))
        self.assertEqual(upload.mesh_id, hashlib.sha256(SPOT.read_bytes()).hexdigest())
        self.assertEqual(upload.stats.faces, 5856)
        self.assertEqual(upload.stats.bytes, SPOT.stat().st_size)

    def test_plan_streams_every_level_of_every_run_then_the_result(self):
        restarts = 2
        streamed = []
        outcome = self.client.plan(str(SPOT), restarts=restarts, seed=11,
                                   on_level=streamed.append)
        result = outcome.result
        num_levels = len(result.level_faces)
        self.assertEqual(num_levels, 5)  # u = 4 coarsening steps reach their targets on spot
        self.assertEqual(result.level_faces[0], 5856)
        self.assertEqual(streamed, outcome.updates)
        self.assertEqual(len(streamed), num_levels * restarts)
        self.assertEqual(sorted({update.run for update in streamed}), list(range(restarts)))
        for run in range(restarts):
            levels = [update for update in streamed if update.run == run]
            self.assertEqual([update.level for update in levels],
                             list(range(num_levels - 1, -1, -1)))
            for update in levels:
                self.assertEqual(update.num_levels, num_levels)
                self.assertEqual(update.level_faces, result.level_faces[update.level])
                self.assertEqual(update.grasp.level, update.level)
                self.assertEqual(len(update.grasp.faces), 3)
                self.assertEqual(len(update.path), update.moves + 1)
            # Strict reach: a run's answer is its last (level-0) climb's end when that is
            # reachable, else the best reachable grasp the run evaluated.
            last, final = levels[-1].grasp, result.runs[run].final_grasp
            self.assertTrue(final.reachable)
            if last.reachable:
                self.assertEqual(list(last.faces), list(final.faces))
                self.assertEqual(last.theta, final.theta)
            else:
                self.assertNotEqual(list(last.faces), list(final.faces))

        self.assertEqual([run.run for run in result.runs], list(range(restarts)))
        thetas = [run.final_grasp.theta for run in result.runs]
        self.assertEqual(result.best_run, thetas.index(max(thetas)))
        self.assertEqual(result.best, result.runs[result.best_run].final_grasp)
        self.assertEqual(result.best.level, 0)
        self.assertEqual(result.mesh_id, hashlib.sha256(SPOT.read_bytes()).hexdigest())

    def test_plan_on_unseen_mesh_uploads_and_retries(self):
        data = unique_mesh(SPOT)
        mesh_id = hashlib.sha256(data).hexdigest()
        with self.assertRaises(GraspdError) as unknown:
            self.client.get_mesh(mesh_id)
        self.assertEqual(unknown.exception.code, "NOT_FOUND")

        first = self.client.plan(data, seed=3)
        self.assertTrue(first.uploaded)
        self.assertEqual(first.result.mesh_id, mesh_id)
        self.assertEqual(len(first.updates), len(first.result.level_faces))
        self.assertEqual(self.client.get_mesh(mesh_id).stats.faces, 5856)

        second = self.client.plan(data, seed=3)
        self.assertFalse(second.uploaded)

    def test_plan_on_unknown_id_is_not_found(self):
        with self.assertRaises(GraspdError) as error:
            self.client.plan("0" * 64)
        self.assertEqual(error.exception.code, "NOT_FOUND")

    def test_same_plan_twice_gives_same_grasp_from_cache(self):
        parameters = {"reach_bound": 0.3, "top_faces": 120}
        first = self.client.plan(str(SPOT), parameters=parameters, seed=42)
        second = self.client.plan(str(SPOT), parameters=parameters, seed=42)
        self.assertFalse(first.result.hierarchy_from_cache)  # no other test uses o = 120
        self.assertTrue(second.result.hierarchy_from_cache)
        self.assertEqual(second.result.best, first.result.best)
        self.assertEqual(list(second.result.level_faces), list(first.result.level_faces))
        hierarchies = self.client.get_mesh(first.result.mesh_id).hierarchies
        self.assertIn((4, 120, list(first.result.level_faces)),
                      [(h.coarsening_steps, h.top_faces, list(h.level_faces))
                       for h in hierarchies])

    def test_evaluate_matches_the_plan(self):
        quality = {"reach_bound": 0.2, "mu": 0.5}
        best = self.client.plan(str(SPOT), parameters=quality, seed=5).result.best
        for name, grasp in [
                ("faces", self.client.evaluate(str(SPOT), best.faces, parameters=quality)),
                ("points", self.client.evaluate_points(
                    [(p.x, p.y, p.z) for p in best.contacts_normalized],
                    [(n.x, n.y, n.z) for n in best.normals], parameters=quality))]:
            with self.subTest(name):
                self.assertAlmostEqual(grasp.q, best.q, delta=1e-12)
                self.assertAlmostEqual(grasp.reachability, best.reachability, delta=1e-12)
                self.assertAlmostEqual(grasp.theta, best.theta, delta=1e-12)
                self.assertEqual(grasp.force_closed, best.force_closed)
        # The parameters reach the server: the default mu = 1 scores the grasp differently.
        self.assertNotAlmostEqual(self.client.evaluate(str(SPOT), best.faces).q, best.q,
                                  delta=1e-6)

    def test_out_of_range_parameter_is_invalid_argument_naming_it(self):
        for field, value in [("contacts", 0), ("reach_bound", -1.0), ("eta", 5)]:
            with self.subTest(field):
                with self.assertRaises(GraspdError) as error:
                    self.client.plan(str(SPOT), parameters={field: value})
                self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
                self.assertIn(field, error.exception.message)
        with self.assertRaises(GraspdError) as error:
            self.client.evaluate(str(SPOT), [0, 1, 2], parameters={"reach_bound": -1.0})
        self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
        self.assertIn("reach_bound", error.exception.message)


    def test_reachable_is_r_at_most_reach_bound_and_no_warning_when_reachable(self):
        # Default parameters: reach_bound r = 0.5, reach_mode strict. On spot with seed 0 the
        # climb ends just above r on level 0, and strict returns a reachable grasp instead.
        outcome = self.client.plan(str(SPOT), seed=0)
        result = outcome.result
        for grasp in [update.grasp for update in outcome.updates] + [result.best]:
            self.assertEqual(grasp.reachable, grasp.reachability <= 0.5,
                             f"level {grasp.level} R {grasp.reachability}")
        self.assertEqual(result.best, result.runs[0].final_grasp)
        self.assertTrue(result.best.reachable)
        self.assertEqual(result.warning, "")

    def test_reach_mode_paper_returns_the_climbs_end(self):
        outcome = self.client.plan(str(SPOT), seed=0, parameters={"reach_mode": "paper"})
        result = outcome.result
        self.assertEqual(result.best.level, 0)
        self.assertEqual(len(result.best.faces), 3)
        self.assertEqual(result.best.reachable, result.best.reachability <= 0.5)
        # The climb's end as it is, reachable or not: the run's last (level-0) update.
        self.assertEqual(outcome.updates[-1].level, 0)
        self.assertEqual(result.best, outcome.updates[-1].grasp)
        self.assertEqual(result.warning, "")  # paper never warns
        # The full name, any case and the number are the same request.
        for reach_mode in ["PAPER", "reach_mode_paper", 2]:
            with self.subTest(reach_mode=reach_mode):
                again = self.client.plan(str(SPOT), seed=0,
                                         parameters={"reach_mode": reach_mode})
                self.assertEqual(again.result.best, result.best)

    def test_strict_with_an_unreachable_bound_warns(self):
        # R = 0 needs coincident contacts: with r = 1e-6 no grasp is reachable.
        for reach_mode in [None, "strict", "REACH_MODE_STRICT", 1]:
            with self.subTest(reach_mode=reach_mode):
                result = self.client.plan(str(SPOT), seed=3, parameters={
                    "reach_bound": 1e-6, "reach_mode": reach_mode}).result
                self.assertFalse(result.best.reachable)
                self.assertGreater(result.best.reachability, 1e-6)
                self.assertIn("no reachable grasp", result.warning)
        # Paper mode returns the unreachable grasp without a warning: the mode reached the server.
        paper = self.client.plan(str(SPOT), seed=3, parameters={
            "reach_bound": 1e-6, "reach_mode": "paper"}).result
        self.assertFalse(paper.best.reachable)
        self.assertEqual(paper.warning, "")

    def test_two_soft_fingers_plan_a_pinch_point_contacts_cannot_hold(self):
        parameters = {"contacts": 2, "contact_model": "soft", "torsional_friction": 0.05}
        best = self.client.plan(str(SPOT), seed=1, parameters=parameters).result.best
        self.assertEqual(len(best.faces), 2)
        self.assertTrue(best.force_closed)
        soft = self.client.evaluate(str(SPOT), list(best.faces),
                                    {"contact_model": "soft", "torsional_friction": 0.05})
        self.assertAlmostEqual(soft.q, best.q, delta=1e-12)
        point = self.client.evaluate(str(SPOT), list(best.faces), {"contact_model": "point"})
        self.assertEqual(point.q, 0.0)
        self.assertFalse(point.force_closed)
        for model in ["SOFT_FINGER", "soft_finger", "CONTACT_MODEL_SOFT_FINGER", 2]:
            with self.subTest(contact_model=model):
                again = self.client.plan(str(SPOT), seed=1,
                                         parameters={**parameters, "contact_model": model})
                self.assertEqual(list(again.result.best.faces), list(best.faces))
        with self.assertRaises(GraspdError) as error:
            self.client.plan(str(SPOT), parameters={"torsional_friction": 0.1})
        self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
        self.assertIn("CONTACT_MODEL_SOFT_FINGER", error.exception.message)
        with self.assertRaisesRegex(ValueError, r"contact_model 'hard' is not one of point, soft"):
            self.client.plan(str(SPOT), parameters={"contact_model": "hard"})

    def test_bad_reach_mode_fails(self):
        with self.assertRaises(GraspdError) as error:
            self.client.plan(str(SPOT), parameters={"reach_mode": 99})
        self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
        self.assertIn("reach_mode", error.exception.message)
        # An unknown name fails in the client, before anything is sent, naming the choices.
        with self.assertRaisesRegex(ValueError,
                                    r"reach_mode 'lenient' is not one of strict, paper"):
            self.client.plan(str(SPOT), parameters={"reach_mode": "lenient"})
        with self.assertRaisesRegex(ValueError, r"reach_mode 'REACH_MODE_PAPR' is not one of"):
            self.client.plan(str(SPOT), parameters={"reach_mode": "REACH_MODE_PAPR"})
        with self.assertRaisesRegex(ValueError,
                                    r"init 'best' is not one of random, kmeans, given, coarse \("):
            self.client.plan(str(SPOT), init="best")

    def test_work_limits_reach_the_server(self):
        outcome = self.client.plan(str(SPOT), seed=3, parameters={
            "max_moved_contacts": 1, "max_candidates_per_step": 10**10})  # above int32
        self.assertEqual(len(outcome.result.best.faces), 3)
        for field, value in [("max_moved_contacts", 9), ("max_candidates_per_step", 0),
                             ("max_candidates_per_step", 5)]:
            with self.subTest(field=field, value=value):
                with self.assertRaises(GraspdError) as error:
                    self.client.plan(str(SPOT), parameters={field: value})
                self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
                self.assertIn(field, error.exception.message)

    def test_certify_streams_tightening_bounds_and_reports_the_optimality(self):
        streamed = []
        outcome = self.client.plan(str(SPOT), seed=1, parameters={"reach_bound": 0.133},
                                   certify={"nodes": 2000}, on_bound=streamed.append)
        optimality = outcome.optimality
        self.assertIsNotNone(optimality)
        self.assertTrue(outcome.result.best.reachable)
        self.assertGreaterEqual(optimality.upper_bound, outcome.result.best.q)
        self.assertGreaterEqual(optimality.gap, 0.0)
        self.assertLessEqual(optimality.gap, 1.0)
        self.assertEqual(optimality.nodes, 2000)
        self.assertEqual(streamed, outcome.bound_updates)
        self.assertGreater(len(streamed), 0)
        bounds = [update.upper_bound for update in streamed]
        self.assertEqual(bounds, sorted(bounds, reverse=True))
        self.assertEqual(bounds[-1], optimality.upper_bound)
        # Seconds as a number; no certify, no optimality.
        self.assertIsNotNone(self.client.plan(str(SPOT), certify=0.2).optimality)
        self.assertIsNone(self.client.plan(str(SPOT)).optimality)
        with self.assertRaises(GraspdError) as error:
            self.client.plan(str(SPOT), certify=601)
        self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
        self.assertIn("certify.seconds", error.exception.message)
        with self.assertRaisesRegex(ValueError, "certify has unknown keys"):
            self.client.plan(str(SPOT), certify={"second": 1})

    def test_evaluation_budget_streams_strictly_better_answers_ending_in_the_best(self):
        # Seed 7 with 20,000 evaluations on spot: a coarse start's answer, then a better random one.
        streamed = []
        outcome = self.client.plan(str(SPOT), seed=7, budget_evaluations=20000,
                                   on_best=streamed.append)
        result = outcome.result
        self.assertTrue(result.HasField("budget"))
        budget = result.budget
        self.assertGreaterEqual(budget.runs, 1)
        self.assertEqual(budget.runs, len(result.runs))
        self.assertGreater(budget.coarse_evaluations, 0)
        self.assertGreaterEqual(budget.evaluations, budget.coarse_evaluations)
        self.assertGreater(budget.seconds, 0)
        # Coarse-search starts first, then random ones (and refinements of the best answer).
        starts = [run.start for run in result.runs]
        coarse = starts.count(COARSE_BEST)
        self.assertGreater(coarse, 0)
        self.assertEqual(starts[:coarse], [COARSE_BEST] * coarse)
        self.assertIn(RANDOM, starts[coarse:])
        for start in starts[coarse:]:
            self.assertNotIn(start, (graspd_pb2.INIT_METHOD_UNSPECIFIED, COARSE_BEST,
                                     graspd_pb2.INIT_METHOD_KMEANS, graspd_pb2.INIT_METHOD_GIVEN))

        self.assertEqual(streamed, outcome.best_updates)
        self.assertGreaterEqual(len(streamed), 1)
        keys = [(update.grasp.reachable, update.grasp.theta) for update in streamed]
        for before, after in zip(keys, keys[1:]):
            self.assertLess(before, after)  # reachable first, then theta
        for before, after in zip(streamed, streamed[1:]):
            self.assertLessEqual(before.evaluations, after.evaluations)
            self.assertLessEqual(before.elapsed_seconds, after.elapsed_seconds)
        for update in streamed:
            self.assertEqual(update.grasp.level, 0)
            self.assertEqual(len(update.grasp.faces), 3)
            self.assertLess(update.run, budget.runs)
            self.assertEqual(update.start, result.runs[update.run].start)
            self.assertLessEqual(update.evaluations, budget.evaluations)
        last = streamed[-1]
        self.assertEqual(list(last.grasp.faces), list(result.best.faces))
        self.assertEqual(last.grasp, result.best)
        self.assertEqual(last.run, result.best_run)
        self.assertEqual(result.runs[result.best_run].final_grasp, result.best)
        self.assertGreater(len(outcome.updates), 0)  # level updates keep coming

    def test_evaluation_budget_gives_the_same_answer_twice(self):
        first = self.client.plan(str(SPOT), seed=7, budget_evaluations=3000)
        second = self.client.plan(str(SPOT), seed=7, budget_evaluations=3000)
        self.assertEqual(list(second.result.best.faces), list(first.result.best.faces))
        self.assertEqual(second.result.best, first.result.best)
        self.assertEqual(second.result.best_run, first.result.best_run)
        self.assertEqual(second.result.budget.runs, first.result.budget.runs)
        self.assertEqual(second.result.budget.evaluations, first.result.budget.evaluations)
        self.assertEqual([list(update.grasp.faces) for update in second.best_updates],
                         [list(update.grasp.faces) for update in first.best_updates])

    def test_time_budget_answers_soon(self):
        started = time.monotonic()
        outcome = self.client.plan(str(SPOT), seed=2, budget_seconds=0.2, timeout=30)
        self.assertLess(time.monotonic() - started, 5.0)
        result = outcome.result
        self.assertTrue(result.HasField("budget"))
        self.assertGreaterEqual(result.budget.runs, 1)
        self.assertLess(result.budget.seconds, 5.0)
        self.assertEqual(result.best.level, 0)
        self.assertEqual(len(result.best.faces), 3)
        self.assertGreaterEqual(len(outcome.best_updates), 1)
        self.assertEqual(outcome.best_updates[-1].grasp, result.best)

    def test_budget_misuse_is_invalid_argument(self):
        for name, kwargs, text in [
                ("restarts", {"budget_evaluations": 3000, "restarts": 3}, "restarts"),
                ("neither limit", {"budget_seconds": 0}, "neither"),
                ("both zero", {"budget_seconds": 0, "budget_evaluations": 0}, "neither"),
                ("kmeans", {"budget_evaluations": 3000, "init": "kmeans"}, "starts"),
                ("negative", {"budget_seconds": -1}, "seconds")]:
            with self.subTest(name):
                with self.assertRaises(GraspdError) as error:
                    self.client.plan(str(SPOT), **kwargs)
                self.assertEqual(error.exception.code, "INVALID_ARGUMENT")
                self.assertIn(text, error.exception.message)

    def test_init_coarse_starts_every_run_from_the_coarse_search(self):
        outcome = self.client.plan(str(SPOT), init="coarse", restarts=3)  # restarts ignored
        result = outcome.result
        self.assertFalse(result.HasField("budget"))
        self.assertEqual(outcome.best_updates, [])
        self.assertGreater(len(result.runs), 0)
        self.assertEqual([init_name(run.start) for run in result.runs],
                         ["coarse"] * len(result.runs))
        self.assertTrue(all(run.start == COARSE_BEST for run in result.runs))
        self.assertEqual(len(outcome.updates), len(result.level_faces) * len(result.runs))
        # The full name is the same request.
        again = self.client.plan(str(SPOT), init="INIT_METHOD_COARSE_BEST")
        self.assertEqual(again.result.best, result.best)
        # Without init, runs start at random.
        self.assertEqual(self.client.plan(str(SPOT), seed=1).result.runs[0].start, RANDOM)

    def test_example_prints_best_updates_and_the_budget(self):
        example = REPOSITORY / "client" / "python" / "examples" / "plan_grasp.py"
        completed = subprocess.run(
            [sys.executable, str(example), str(SPOT), "--budget-evals", "3000", "--seed", "1"],
            capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(completed.returncode, 0, completed.stderr)
        lines = completed.stdout.splitlines()
        self.assertRegex(lines[0], r"^mesh .*: id [0-9a-f]{64}, 5856 faces")
        best_line = (r"^new best: run \d+ start [a-z_]+  grasp \[\d+ \d+ \d+\]  "
                     r"Q [0-9.]+  R [0-9.]+  theta [-+][0-9.]+  (un)?reachable  "
                     r"(not )?force-closed  at [0-9.]+ s, \d+ evaluations$")
        updates = [line for line in lines[1:] if re.match(best_line, line)]
        self.assertGreaterEqual(len(updates), 1, completed.stdout)
        self.assertEqual(lines[1:1 + len(updates)], updates)  # no level lines in between
        self.assertRegex(lines[1 + len(updates)],
                         r"^budget: \d+ runs \(\d+ discarded\), \d+ evaluations "
                         r"\(\d+ coarse\), [0-9.]+ s$")
        self.assertRegex(lines[2 + len(updates)], r"^best run \d+: faces ")


if __name__ == "__main__":
    unittest.main(verbosity=2)
