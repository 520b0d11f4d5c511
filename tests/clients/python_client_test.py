"""End-to-end tests of graspd_client against the real graspd at $GRASPD_SERVER.

Run through tests/clients/with_server.sh, with the generated stubs and client/python on
PYTHONPATH (tests/clients/python.cmake does both).
"""

import hashlib
import os
import pathlib
import unittest
import uuid

from graspd_client import GraspdClient, GraspdError

MESHES = pathlib.Path(__file__).resolve().parents[1] / "data" / "meshes"
SPOT = MESHES / "spot.obj"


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
            self.assertEqual(list(levels[-1].grasp.faces),
                             list(result.runs[run].final_grasp.faces))
            self.assertEqual(levels[-1].grasp.theta, result.runs[run].final_grasp.theta)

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


if __name__ == "__main__":
    unittest.main(verbosity=2)
