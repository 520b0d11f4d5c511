'use strict';
// The Node.js client (client/node) over TLS with a bearer token, against a real graspd with
// TLS and --auth_token_file (tests/clients/with_tls_server.sh sets GRASPD_SERVER,
// GRASPD_TEST_CERTS and GRASPD_TEST_TOKEN_FILE):
//
//   tests/clients/with_tls_server.sh build/server/graspd -- node --test tests/clients/node_tls_test.js

const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');

const { GraspdClient, readTokenFile } = require(path.join(__dirname, '..', '..', 'client', 'node', 'lib', 'graspd_client.js'));

const SERVER = process.env.GRASPD_SERVER;
const CERTS = process.env.GRASPD_TEST_CERTS || '.';
const CUBE = path.join(__dirname, '..', 'data', 'meshes', 'cube.obj');
const rootCerts = fs.readFileSync(path.join(CERTS, 'ca.pem'));
const token = readTokenFile(process.env.GRASPD_TEST_TOKEN_FILE);

async function withClient(options, body) {
  const client = new GraspdClient(SERVER, { timeoutMs: 60000, ...options });
  try {
    return await body(client);
  } finally {
    client.close();
  }
}

test('TLS and the right token: plans succeed', () =>
  withClient({ rootCerts, token }, async (client) => {
    assert.equal(await client.health(), 'SERVING');
    const plan = await client.plan(CUBE, { parameters: { coarsening_steps: 1 } });
    assert.ok(plan.updates.length > 0);
    assert.equal(plan.result.runs.length, 1);
  }));

test('without a token: UNAUTHENTICATED, but health serves', () =>
  withClient({ rootCerts }, async (client) => {
    assert.equal(await client.health(), 'SERVING');
    await assert.rejects(client.plan(CUBE, { parameters: { coarsening_steps: 1 } }), (err) => {
      assert.equal(err.code, 'UNAUTHENTICATED');
      assert.match(err.message, /missing bearer token/);
      return true;
    });
  }));

test('a wrong token: UNAUTHENTICATED', () =>
  withClient({ rootCerts, token: `x${token}` }, async (client) => {
    await assert.rejects(client.getMesh('0'.repeat(64)), { code: 'UNAUTHENTICATED' });
  }));

test('a client trusting the wrong CA: the handshake fails (UNAVAILABLE)', () =>
  withClient({ rootCerts: fs.readFileSync(path.join(CERTS, 'other-ca.pem')), token, timeoutMs: 20000 }, async (client) => {
    await assert.rejects(client.health(), { code: 'UNAVAILABLE' });
  }));
