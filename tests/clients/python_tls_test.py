"""graspd_client over TLS with a bearer token, against the real graspd at $GRASPD_SERVER.

Run through tests/clients/with_tls_server.sh (the server has TLS and --auth_token_file; the
test CA and the token are in $GRASPD_TEST_CERTS and $GRASPD_TEST_TOKEN_FILE).
"""

import os
import pathlib
import unittest

from graspd_client import GraspdClient, GraspdError, read_token_file

CUBE = pathlib.Path(__file__).resolve().parents[1] / "data" / "meshes" / "cube.obj"
CERTS = pathlib.Path(os.environ.get("GRASPD_TEST_CERTS", "."))


class PythonTlsTest(unittest.TestCase):
    server = os.environ["GRASPD_SERVER"]
    token = read_token_file(os.environ["GRASPD_TEST_TOKEN_FILE"])
    ca = (CERTS / "ca.pem").read_bytes()

    def test_tls_and_token_plan(self):
        with GraspdClient(self.server, timeout=60, root_certificates=self.ca,
                          token=self.token) as client:
            self.assertEqual(client.health(), "SERVING")
            outcome = client.plan(str(CUBE), parameters={"coarsening_steps": 1})
            self.assertGreater(len(outcome.updates), 0)
            self.assertEqual(len(outcome.result.runs), 1)
            self.assertEqual(client.get_mesh(outcome.result.mesh_id).mesh_id,
                             outcome.result.mesh_id)

    def test_without_token_unauthenticated_but_health_serves(self):
        with GraspdClient(self.server, timeout=60, root_certificates=self.ca) as client:
            self.assertEqual(client.health(), "SERVING")
            with self.assertRaises(GraspdError) as caught:
                client.plan(str(CUBE), parameters={"coarsening_steps": 1})
            self.assertEqual(caught.exception.code, "UNAUTHENTICATED")
            self.assertIn("missing bearer token", str(caught.exception))
        with GraspdClient(self.server, timeout=60, root_certificates=self.ca,
                          token="not-" + self.token) as client:
            with self.assertRaises(GraspdError) as caught:
                client.get_mesh("0" * 64)
            self.assertEqual(caught.exception.code, "UNAUTHENTICATED")

    def test_wrong_ca_fails_the_handshake(self):
        with GraspdClient(self.server, timeout=20,
                          root_certificates=(CERTS / "other-ca.pem").read_bytes(),
                          token=self.token) as client:
            with self.assertRaises(GraspdError) as caught:
                client.health()
            self.assertEqual(caught.exception.code, "UNAVAILABLE")


if __name__ == "__main__":
    unittest.main()
