'use strict';
// End-to-end test of the Node.js client (client/node) against a real graspd, whose address
// GRASPD_SERVER gives (tests/clients/with_server.sh sets it):
//
//   tests/clients/with_server.sh build/server/graspd -- node --test tests/clients/node_client_test.js

const test = require('node:test');
const assert = require('node:assert/strict');
const { execFileSync } = require('node:child_process');
const crypto = require('node:crypto');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const { GraspdClient, GraspdError } = require(path.join(__dirname, '..', '..', 'client', 'node', 'lib', 'graspd_client.js'));

const SERVER = process.env.GRASPD_SERVER;
const MESHES = path.join(__dirname, '..', 'data', 'meshes');
const SPOT = path.join(MESHES, 'spot.obj');
const SPOT_BYTES = fs.readFileSync(SPOT);
const EXAMPLE = path.join(__dirname, '..', '..', 'client', 'node', 'examples', 'plan_grasp.js');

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
    // Strict reach: the run's answer is its last (level-0) climb's end when that is reachable,
    // else the best reachable grasp the run evaluated.
    const last = levels[levels.length - 1];
    const runResult = result.runs[run];
    assert.equal(runResult.run, run);
    assert.equal(runResult.final_grasp.reachable, true);
    if (last.grasp.reachable) {
      assert.deepEqual(last.grasp.faces, runResult.final_grasp.faces);
      assert.equal(last.grasp.theta, runResult.final_grasp.theta);
    } else {
      assert.notDeepEqual(last.grasp.faces, runResult.final_grasp.faces);
    }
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

test('reachable is R <= reach_bound, and a reachable best comes without a warning', async () => {
  // Default parameters: reach_bound r = 0.5, reach_mode strict. On spot with seed 0 the climb
  // ends just above r on level 0, and strict returns a reachable grasp instead.
  const { result, updates } = await client.plan(SPOT, { seed: 0 });
  for (const g of [...updates.map((u) => u.grasp), result.best]) {
    assert.equal(typeof g.reachable, 'boolean');
    assert.equal(g.reachable, g.reachability <= 0.5, `level ${g.level} R ${g.reachability}`);
  }
  assert.deepEqual(result.best, result.runs[0].final_grasp);
  assert.equal(result.best.reachable, true);
  assert.equal(result.warning, '');
});

test('reach_mode paper is accepted and returns the climb end as it is', async () => {
  const { result, updates } = await client.plan(SPOT, { seed: 0, parameters: { reach_mode: 'paper' } });
  assert.equal(result.best.level, 0);
  assert.equal(result.best.faces.length, 3);
  assert.equal(result.best.reachable, result.best.reachability <= 0.5);
  // Reachable or not: the run's last (level-0) update.
  const last = updates[updates.length - 1];
  assert.equal(last.level, 0);
  assert.deepEqual(result.best, last.grasp);
  assert.equal(result.warning, ''); // paper never warns
  // The full name, any case and the number are the same request.
  for (const reachMode of ['PAPER', 'reach_mode_paper', 2]) {
    const again = await client.plan(SPOT, { seed: 0, parameters: { reach_mode: reachMode } });
    assert.deepEqual(again.result.best, result.best, `reach_mode ${reachMode}`);
  }
});

test('strict with a reach_bound no grasp meets returns an unreachable best and a warning', async () => {
  // R = 0 needs coincident contacts: with r = 1e-6 no grasp is reachable.
  for (const reachMode of [undefined, 'strict', 'REACH_MODE_STRICT', 1]) {
    const { result } = await client.plan(SPOT, { seed: 3, parameters: { reach_bound: 1e-6, reach_mode: reachMode } });
    assert.equal(result.best.reachable, false, `reach_mode ${reachMode}`);
    assert.ok(result.best.reachability > 1e-6);
    assert.match(result.warning, /no reachable grasp/);
  }
  // Paper returns the unreachable grasp without a warning: the mode reached the server.
  const paper = await client.plan(SPOT, { seed: 3, parameters: { reach_bound: 1e-6, reach_mode: 'paper' } });
  assert.equal(paper.result.best.reachable, false);
  assert.equal(paper.result.warning, '');
});

test('two soft fingers plan a force-closed pinch; point contacts score it 0', async () => {
  const parameters = { contacts: 2, contact_model: 'soft', torsional_friction: 0.05 };
  const { result } = await client.plan(SPOT, { seed: 1, parameters });
  assert.equal(result.best.faces.length, 2);
  assert.equal(result.best.force_closed, true);
  const soft = await client.evaluate(SPOT, result.best.faces, parameters);
  assert.ok(Math.abs(soft.grasp.q - result.best.q) <= 1e-12, `${soft.grasp.q} vs ${result.best.q}`);
  const point = await client.evaluate(SPOT, result.best.faces, { contact_model: 'point' });
  assert.equal(point.grasp.q, 0);
  assert.equal(point.grasp.force_closed, false);
  for (const model of ['SOFT_FINGER', 'contact_model_soft_finger', 2]) {
    const again = await client.plan(SPOT, { seed: 1, parameters: { ...parameters, contact_model: model } });
    assert.deepEqual(again.result.best.faces, result.best.faces, `contact_model ${model}`);
  }
  const gamma = await rejectsWith(client.plan(SPOT, { parameters: { torsional_friction: 0.1 } }), 'INVALID_ARGUMENT');
  assert.match(gamma.details, /CONTACT_MODEL_SOFT_FINGER/);
  const local = await rejectsWith(client.plan(SPOT, { parameters: { contact_model: 'hard' } }), 'INVALID_ARGUMENT');
  assert.match(local.details, /^contact_model "hard" is not one of point, soft, soft_finger$/);
});

test('a reach_mode outside the enum is the server INVALID_ARGUMENT, an unknown name the client', async () => {
  const server = await rejectsWith(client.plan(SPOT, { parameters: { reach_mode: 99 } }), 'INVALID_ARGUMENT');
  assert.match(server.details, /reach_mode/);
  for (const name of ['lenient', 'REACH_MODE_PAPR', 'constructor']) {
    const local = await rejectsWith(client.plan(SPOT, { parameters: { reach_mode: name } }), 'INVALID_ARGUMENT');
    assert.equal(local.grpcCode, 3);
    assert.match(local.details, /^reach_mode ".*" is not one of strict, paper$/);
    assert.ok(local.details.includes(JSON.stringify(name)), local.details);
  }
});

test('max_moved_contacts and max_candidates_per_step (int64) reach the server', async () => {
  // Above int32, as a number, a decimal string and a bigint.
  for (const cap of [1e10, '10000000000', 10000000000n]) {
    const { result } = await client.plan(SPOT, {
      seed: 3,
      parameters: { max_moved_contacts: 1, max_candidates_per_step: cap },
    });
    assert.equal(result.best.faces.length, 3, `max_candidates_per_step ${typeof cap}`);
  }
  for (const [field, value] of [
    ['max_moved_contacts', 9],
    ['max_candidates_per_step', 5],
    ['max_candidates_per_step', '5'],
    ['max_candidates_per_step', 5n],
  ]) {
    const err = await rejectsWith(client.plan(SPOT, { parameters: { [field]: value } }), 'INVALID_ARGUMENT');
    assert.match(err.details, new RegExp(field), `${field} = ${value}`);
  }
  // evaluate() takes plan()'s parameters and drops the search-only fields.
  const { grasp } = await client.evaluate(SPOT, [0, 1, 2], {
    reach_bound: 0.4,
    reach_mode: 'paper',
    max_moved_contacts: 1,
    max_candidates_per_step: 5n,
  });
  assert.equal(grasp.faces.length, 3);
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

test('certify streams tightening bounds and reports the optimality', async () => {
  const seen = [];
  const { result, boundUpdates } = await client.plan(SPOT, {
    seed: 1,
    parameters: { reach_bound: 0.133 },
    certify: { nodes: 2000 },
    onBound: (b) => seen.push(b),
  });
  const optimality = result.optimality;
  assert.ok(optimality, 'result.optimality must be set with certify');
  assert.ok(result.best.reachable);
  assert.ok(optimality.upper_bound >= result.best.q);
  assert.ok(optimality.gap >= 0 && optimality.gap <= 1, `gap ${optimality.gap}`);
  assert.equal(Number(optimality.nodes), 2000);
  assert.equal(seen.length, boundUpdates.length);
  assert.ok(boundUpdates.length >= 1);
  for (let i = 1; i < boundUpdates.length; i += 1) {
    assert.ok(boundUpdates[i].upper_bound <= boundUpdates[i - 1].upper_bound);
  }
  assert.equal(boundUpdates[boundUpdates.length - 1].upper_bound, optimality.upper_bound);
  // Seconds as a number; without certify no optimality; out of range is INVALID_ARGUMENT.
  assert.ok((await client.plan(SPOT, { certify: 0.2 })).result.optimality);
  const plain = await client.plan(SPOT, {});
  assert.equal(plain.result.optimality, null);
  assert.deepEqual(plain.boundUpdates, []);
  await rejectsWith(client.plan(SPOT, { certify: { nodes: -1 } }), 'INVALID_ARGUMENT');
  await rejectsWith(client.plan(SPOT, { certify: { second: 1 } }), 'INVALID_ARGUMENT');
});

test('an evaluation budget streams strictly better answers, the last one the best', async () => {
  // Seed 7 with 20,000 evaluations on spot: a coarse start's answer, then a better random one.
  const seen = [];
  const { result, updates, bestUpdates } = await client.plan(SPOT, {
    seed: 7,
    budget: { evaluations: 20000 },
    onBest: (b) => seen.push(b),
  });
  const budget = result.budget;
  assert.ok(budget, 'result.budget must be set with a budget');
  assert.ok(budget.runs >= 1);
  assert.equal(budget.runs, result.runs.length);
  assert.ok(Number(budget.coarse_evaluations) > 0);
  assert.ok(Number(budget.evaluations) >= Number(budget.coarse_evaluations));
  assert.ok(budget.seconds > 0);
  // Coarse-search starts first, then random ones (and refinements of the best answer).
  const starts = result.runs.map((r) => r.start);
  const coarse = starts.filter((s) => s === 'INIT_METHOD_COARSE_BEST').length;
  assert.ok(coarse > 0, `starts ${starts}`);
  assert.deepEqual(starts.slice(0, coarse), Array(coarse).fill('INIT_METHOD_COARSE_BEST'));
  assert.ok(starts.slice(coarse).includes('INIT_METHOD_RANDOM'), `starts ${starts}`);
  const requestable = ['INIT_METHOD_UNSPECIFIED', 'INIT_METHOD_COARSE_BEST', 'INIT_METHOD_KMEANS', 'INIT_METHOD_GIVEN'];
  assert.ok(!starts.slice(coarse).some((s) => requestable.includes(s)), `starts ${starts}`);

  assert.equal(seen.length, bestUpdates.length);
  seen.forEach((b, i) => assert.equal(b, bestUpdates[i]));
  assert.ok(bestUpdates.length >= 1);
  for (let i = 1; i < bestUpdates.length; i += 1) {
    const [before, after] = [bestUpdates[i - 1], bestUpdates[i]];
    // Reachable first, then theta.
    assert.ok(
      Number(after.grasp.reachable) > Number(before.grasp.reachable) ||
        (after.grasp.reachable === before.grasp.reachable && after.grasp.theta > before.grasp.theta),
      `update ${i} is not better: ${JSON.stringify([before.grasp.theta, after.grasp.theta])}`,
    );
    assert.ok(Number(after.evaluations) >= Number(before.evaluations));
    assert.ok(after.elapsed_seconds >= before.elapsed_seconds);
  }
  for (const b of bestUpdates) {
    assert.equal(b.grasp.level, 0);
    assert.equal(b.grasp.faces.length, 3);
    assert.ok(b.run < budget.runs);
    assert.equal(b.start, result.runs[b.run].start);
    assert.ok(Number(b.evaluations) <= Number(budget.evaluations));
  }
  const last = bestUpdates[bestUpdates.length - 1];
  assert.deepEqual(last.grasp.faces, result.best.faces);
  assert.deepEqual(last.grasp, result.best);
  assert.equal(last.run, result.best_run);
  assert.deepEqual(result.runs[result.best_run].final_grasp, result.best);
  assert.ok(updates.length > 0); // level updates keep coming
});

test('the same evaluation budget and seed give the same answer twice', async () => {
  const options = { seed: 7, budget: { evaluations: '3000' } }; // int64 as a decimal string
  const first = await client.plan(SPOT, options);
  const second = await client.plan(SPOT, { seed: 7, budget: { evaluations: 3000n } });
  assert.deepEqual(second.result.best.faces, first.result.best.faces);
  assert.deepEqual(second.result.best, first.result.best);
  assert.equal(second.result.best_run, first.result.best_run);
  assert.equal(second.result.budget.runs, first.result.budget.runs);
  assert.equal(second.result.budget.evaluations, first.result.budget.evaluations);
  assert.deepEqual(
    second.bestUpdates.map((b) => b.grasp.faces),
    first.bestUpdates.map((b) => b.grasp.faces),
  );
});

test('a time budget of 0.2 s answers within a few seconds', async () => {
  const started = Date.now();
  const { result, bestUpdates } = await client.plan(SPOT, { seed: 2, budget: { seconds: 0.2 }, timeoutMs: 30000 });
  assert.ok(Date.now() - started < 5000, `took ${Date.now() - started} ms`);
  assert.ok(result.budget);
  assert.ok(result.budget.runs >= 1);
  assert.ok(result.budget.seconds < 5);
  assert.equal(result.best.level, 0);
  assert.equal(result.best.faces.length, 3);
  assert.ok(bestUpdates.length >= 1);
  assert.deepEqual(bestUpdates[bestUpdates.length - 1].grasp, result.best);
});

test('a budget with restarts, without a limit or with another init is INVALID_ARGUMENT', async () => {
  for (const [options, pattern] of [
    [{ budget: { evaluations: 3000 }, restarts: 3 }, /restarts/],
    [{ budget: {} }, /neither/],
    [{ budget: { seconds: 0, evaluations: 0 } }, /neither/],
    [{ budget: { evaluations: 3000 }, init: 'kmeans' }, /starts/],
    [{ budget: { seconds: -1 } }, /seconds/],
  ]) {
    const err = await rejectsWith(client.plan(SPOT, options), 'INVALID_ARGUMENT');
    assert.match(err.details, pattern, JSON.stringify(options));
  }
  // A misspelt budget field or a budget that is no object fails in the client.
  const typo = await rejectsWith(client.plan(SPOT, { budget: { secs: 1 } }), 'INVALID_ARGUMENT');
  assert.match(typo.details, /unknown budget field "secs"/);
  const notObject = await rejectsWith(client.plan(SPOT, { budget: 5 }), 'INVALID_ARGUMENT');
  assert.match(notObject.details, /budget must be an object/);
});

test('init coarse plans without a budget and starts every run from the coarse search', async () => {
  const { result, updates, bestUpdates } = await client.plan(SPOT, { init: 'coarse', restarts: 3 }); // restarts ignored
  assert.equal(result.budget, null);
  assert.deepEqual(bestUpdates, []);
  assert.ok(result.runs.length > 0);
  for (const r of result.runs) assert.equal(r.start, 'INIT_METHOD_COARSE_BEST', `run ${r.run}`);
  assert.equal(updates.length, result.level_faces.length * result.runs.length);
  // The full name is the same request.
  const again = await client.plan(SPOT, { init: 'INIT_METHOD_COARSE_BEST' });
  assert.deepEqual(again.result.best, result.best);
  // Without init, runs start at random.
  const plain = await client.plan(SPOT, { seed: 1 });
  assert.equal(plain.result.runs[0].start, 'INIT_METHOD_RANDOM');
  const local = await rejectsWith(client.plan(SPOT, { init: 'best' }), 'INVALID_ARGUMENT');
  assert.match(local.details, /^init "best" is not one of random, kmeans, given, coarse$/);
});

test('an onBest that throws cancels the plan and rejects with its error', async () => {
  const boom = new Error('enough');
  await assert.rejects(
    client.plan(SPOT, {
      budget: { evaluations: 3000 },
      onBest: () => {
        throw boom;
      },
    }),
    (err) => err === boom,
  );
});

test('the example prints one line per best update, then the budget', () => {
  const out = execFileSync(process.execPath, [EXAMPLE, SPOT, '--budget-evals', '3000', '--seed', '1'], {
    encoding: 'utf8',
    timeout: 60000,
  });
  const lines = out.trimEnd().split('\n');
  assert.match(lines[0], /^mesh .*: id [0-9a-f]{64}, 5856 faces/);
  const bestLine = new RegExp(
    [
      String.raw`^new best: run \d+ start [a-z_]+  grasp \[\d+ \d+ \d+\]  `,
      String.raw`Q [0-9.]+  R [0-9.]+  theta [-+][0-9.]+  (un)?reachable  (not )?force-closed  `,
      String.raw`at [0-9.]+ s, \d+ evaluations$`,
    ].join(''),
  );
  let n = 1;
  while (n < lines.length && bestLine.test(lines[n])) n += 1;
  assert.ok(n >= 2, out); // at least one update, and no level lines before them
  assert.match(lines[n], /^budget: \d+ runs \(\d+ discarded\), \d+ evaluations \(\d+ coarse\), [0-9.]+ s$/);
  assert.match(lines[n + 1], /^best run \d+: faces /);
  assert.ok(!lines.some((l) => / level \d+\/\d+ /.test(l)), out);
});
