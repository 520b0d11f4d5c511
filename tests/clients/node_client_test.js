'use strict';
// End-to-end test of the Node.js client (client/node) against a real graspd, whose address
// GRASPD_SERVER gives (tests/clients/with_server.sh sets it):
//
//   tests/clients/with_server.sh build/server/graspd -- node --test tests/clients/node_client_test.js

const test = require('node:test');
const assert = require('node:assert/strict');
const crypto = require('node:crypto');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const { GraspdClient, GraspdError } = require(path.join(__dirname, '..', '..', 'client', 'node', 'lib', 'graspd_client.js'));

const SERVER = process.env.GRASPD_SERVER;
const MESHES = path.join(__dirname, '..', 'data', 'meshes');
const SPOT = path.join(MESHES, 'spot.obj');
const SPOT_BYTES = fs.readFileSync(SPOT);

const sha256 = (bytes) => crypto.createHash('sha256').update(bytes).digest('hex');
/** Spot with a unique comment line: the same geometry, bytes no server has seen. */
const freshSpot = (tag) => Buffer.concat([SPOT_BYTES, Buffer.from(`\n# ${tag} ${crypto.randomUUID()}\n`)]);

let client;
test.before(() => {
  assert.ok(SERVER, 'GRASPD_SERVER is not set: run this through tests/clients/with_server.sh');
  client = new GraspdClient(SERVER, { timeoutMs: 120000 });
});
test.after(() => client && client.close());

/** Asserts that `promise` rejects with a GraspdError of `code`; returns the error. */
async function rejectsWith(promise, code) {
  let error = null;
  try {
    await promise;
  } catch (err) {
    error = err;
  }
  assert.ok(error, `expected a ${code} rejection, but the call succeeded`);
  assert.ok(error instanceof GraspdError, `expected a GraspdError, got ${error && error.stack}`);
  assert.equal(error.code, code, error.message);
  assert.equal(typeof error.details, 'string');
  return error;
}

test('health() is SERVING', async () => {
  assert.equal(await client.health(), 'SERVING');
});

test('upload returns the SHA-256 of the bytes, then the same id with already_present', async () => {
  const bytes = freshSpot('upload');
  const first = await client.uploadBytes(bytes, { fileName: 'spot.obj' });
  assert.match(first.mesh_id, /^[0-9a-f]{64}$/);
  assert.equal(first.mesh_id, sha256(bytes));
  assert.equal(first.already_present, false);
  assert.equal(Number(first.stats.faces), 5856);
  assert.equal(Number(first.stats.bytes), bytes.length);
  assert.equal(first.stats.closed, true);
  assert.ok(first.stats.bounding_radius > 0);

  const second = await client.uploadBytes(bytes, { fileName: 'spot.obj' });
  assert.equal(second.mesh_id, first.mesh_id);
  assert.equal(second.already_present, true);

  // The same bytes from a file (streamed in chunks, format from the extension).
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'graspd-node-'));
  try {
    const file = path.join(dir, 'copy.obj');
    fs.writeFileSync(file, bytes);
    const third = await client.uploadFile(file);
    assert.equal(third.mesh_id, first.mesh_id);
    assert.equal(third.already_present, true);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }

  const described = await client.getMesh(first.mesh_id);
  assert.equal(described.mesh_id, first.mesh_id);
  assert.equal(described.stats.faces, first.stats.faces);
});

test('an unreadable mesh is rejected with INVALID_ARGUMENT', async () => {
  const err = await rejectsWith(
    client.uploadBytes(Buffer.from(`this is not a mesh ${crypto.randomUUID()}\n`), { fileName: 'junk.obj' }),
    'INVALID_ARGUMENT',
  );
  assert.ok(err.details.length > 0);
});

test('plan on spot with restarts=2 streams every level of every run, top first, then the result', async () => {
  const seen = [];
  const { result, updates } = await client.plan(SPOT, {
    restarts: 2,
    seed: 11,
    onLevel: (u) => seen.push(u),
  });
  // onLevel saw exactly the updates, in arrival order.
  assert.equal(seen.length, updates.length);
  seen.forEach((u, i) => assert.equal(u, updates[i]));

  const numLevels = result.level_faces.length;
  assert.ok(numLevels >= 2, `spot should have a hierarchy, got levels ${result.level_faces}`);
  assert.equal(result.level_faces[0], 5856);
  assert.equal(updates.length, numLevels * 2);
  for (const run of [0, 1]) {
    const levels = updates.filter((u) => u.run === run);
    assert.deepEqual(
      levels.map((u) => u.level),
      [...Array(numLevels).keys()].reverse(),
      `run ${run}'s levels must arrive top first`,
    );
    for (const u of levels) {
      assert.equal(u.num_levels, numLevels);
      assert.equal(u.level_faces, result.level_faces[u.level]);
      assert.equal(u.grasp.faces.length, 3);
      assert.ok(u.grasp.faces.every((f) => f >= 0 && f < u.level_faces), `faces ${u.grasp.faces} on level ${u.level}`);
      assert.equal(u.path.length, u.moves + 1);
    }
    // The run's last (level-0) update is its final grasp.
    const last = levels[levels.length - 1];
    const runResult = result.runs[run];
    assert.equal(runResult.run, run);
    assert.deepEqual(last.grasp.faces, runResult.final_grasp.faces);
    assert.equal(last.grasp.theta, runResult.final_grasp.theta);
  }
  assert.deepEqual(new Set(updates.map((u) => u.run)), new Set([0, 1]));

  // best is the highest-theta final grasp (lowest run on ties).
  assert.equal(result.runs.length, 2);
  let bestRun = 0;
  result.runs.forEach((r, i) => {
    if (r.final_grasp.theta > result.runs[bestRun].final_grasp.theta) bestRun = i;
  });
  assert.equal(result.best_run, bestRun);
  assert.deepEqual(result.best.faces, result.runs[bestRun].final_grasp.faces);
  assert.equal(result.best.theta, result.runs[bestRun].final_grasp.theta);
  assert.equal(result.best.q, result.runs[bestRun].final_grasp.q);
  assert.equal(result.best.level, 0);
  assert.equal(result.best.contacts_original.length, 3);
  assert.equal(result.best.normals.length, 3);
  assert.equal(result.mesh_id, sha256(SPOT_BYTES));
});

test('the raw Plan stream ends with exactly one result, after every level update', async () => {
  const { mesh_id } = await client.uploadFile(SPOT);
  const kinds = await new Promise((resolve, reject) => {
    const out = [];
    const call = client.stub.Plan({ mesh_id, restarts: 2, seed: 5 }, { deadline: Date.now() + 120000 });
    call.on('data', (m) => out.push(m.update));
    call.on('error', reject);
    call.on('end', () => resolve(out));
  });
  assert.equal(kinds[kinds.length - 1], 'result');
  assert.equal(kinds.filter((k) => k === 'result').length, 1);
  assert.ok(kinds.slice(0, -1).every((k) => k === 'level_update'));
  assert.ok(kinds.length > 2);
});

test('planning a mesh the server has never seen uploads it transparently', async () => {
  const bytes = freshSpot('unseen');
  const id = sha256(bytes);
  await rejectsWith(client.getMesh(id), 'NOT_FOUND'); // really unseen

  const first = await client.plan(bytes, { fileName: 'spot.obj' });
  assert.equal(first.uploaded, true);
  assert.equal(first.meshId, id);
  assert.equal(first.result.mesh_id, id);
  assert.equal(first.result.best.faces.length, 3);
  assert.equal((await client.getMesh(id)).mesh_id, id);

  const again = await client.plan(bytes, { fileName: 'spot.obj' });
  assert.equal(again.uploaded, false);

  // The same through a file path.
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'graspd-node-'));
  try {
    const file = path.join(dir, 'unseen.obj');
    const fileBytes = freshSpot('unseen-file');
    fs.writeFileSync(file, fileBytes);
    const fromFile = await client.plan(file);
    assert.equal(fromFile.uploaded, true);
    assert.equal(fromFile.meshId, sha256(fileBytes));
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

test('an unknown id without bytes rejects with NOT_FOUND saying to upload', async () => {
  const err = await rejectsWith(client.plan({ meshId: sha256(Buffer.from(crypto.randomUUID())) }), 'NOT_FOUND');
  assert.match(err.details, /upload/i);
});

test('a second identical plan gives the same faces from the cached hierarchy', async () => {
  const bytes = freshSpot('cache'); // a hierarchy no earlier test built
  const options = { restarts: 2, seed: 99, parameters: { reach_bound: 0.45 }, fileName: 'spot.obj' };
  const first = await client.plan(bytes, options);
  assert.equal(first.result.hierarchy_from_cache, false);
  const second = await client.plan(bytes, options);
  assert.equal(second.uploaded, false);
  assert.equal(second.result.hierarchy_from_cache, true);
  assert.deepEqual(second.result.best.faces, first.result.best.faces);
  assert.equal(second.result.best.theta, first.result.best.theta);
  assert.deepEqual(
    second.result.runs.map((r) => r.final_grasp.faces),
    first.result.runs.map((r) => r.final_grasp.faces),
  );
  assert.deepEqual(second.result.level_faces, first.result.level_faces);
});

test('evaluate on the planned faces gives the plan best Q, R and theta', async () => {
  const parameters = { reach_bound: 0.4, mu: 0.8, contacts: 3 };
  const { result } = await client.plan(SPOT, { seed: 3, parameters });
  const best = result.best;
  const { grasp } = await client.evaluate(SPOT, best.faces, parameters);
  assert.deepEqual(grasp.faces, best.faces);
  for (const field of ['q', 'reachability', 'theta']) {
    assert.ok(
      Math.abs(grasp[field] - best[field]) <= 1e-12,
      `${field}: evaluate ${grasp[field]} vs plan ${best[field]}`,
    );
  }
  assert.equal(grasp.force_closed, best.force_closed);
  // The parameters matter: with another friction coefficient Q differs.
  const other = await client.evaluate(SPOT, best.faces, { mu: 0.2 });
  assert.ok(Math.abs(other.grasp.q - best.q) > 1e-6, `mu 0.2 gave the same Q ${other.grasp.q}`);
});

test('out-of-range parameters reject with INVALID_ARGUMENT naming the field', async () => {
  const contacts = await rejectsWith(client.plan(SPOT, { parameters: { contacts: 0 } }), 'INVALID_ARGUMENT');
  assert.match(contacts.details, /contacts/);
  const reach = await rejectsWith(client.plan(SPOT, { parameters: { reach_bound: -1 } }), 'INVALID_ARGUMENT');
  assert.match(reach.details, /reach_bound/);
  const evalReach = await rejectsWith(
    client.evaluate(SPOT, [0, 1, 2], { reach_bound: -1 }),
    'INVALID_ARGUMENT',
  );
  assert.match(evalReach.details, /reach_bound/);
  const restarts = await rejectsWith(client.plan(SPOT, { restarts: 0 }), 'INVALID_ARGUMENT');
  assert.match(restarts.details, /restarts/);
  // A misspelt parameter fails in the client instead of silently taking the default.
  const typo = await rejectsWith(client.plan(SPOT, { parameters: { reach_bnd: 0.3 } }), 'INVALID_ARGUMENT');
  assert.match(typo.details, /reach_bnd/);
});

test('an onLevel that throws cancels the plan and rejects with its error', async () => {
  const boom = new Error('stop here');
  let calls = 0;
  await assert.rejects(
    client.plan(SPOT, {
      onLevel: () => {
        calls += 1;
        throw boom;
      },
    }),
    (err) => err === boom,
  );
  assert.equal(calls, 1);
});

test('a deadline that has passed rejects with DEADLINE_EXCEEDED', async () => {
  await rejectsWith(client.plan(SPOT, { restarts: 50, timeoutMs: 1 }), 'DEADLINE_EXCEEDED');
});
