#!/usr/bin/env node
'use strict';
// Plans a grasp on a mesh with graspd and prints every refined level as it arrives.
//
//   node plan_grasp.js [--server HOST:PORT] MESH [--r R] [--seed S] [--restarts N]
//
// --server defaults to $GRASPD_SERVER, else 127.0.0.1:50051. --r is the reachability bound in
// normalised units (the mesh fits the unit ball). Exits 1 with the server's message on error.

const path = require('node:path');
const { parseArgs } = require('node:util');
const { GraspdClient, GraspdError } = require(path.join(__dirname, '..', 'lib', 'graspd_client.js'));

const USAGE = 'usage: plan_grasp.js [--server HOST:PORT] MESH [--r R] [--seed S] [--restarts N]';

function parse() {
  const { values, positionals } = parseArgs({
    allowPositionals: true,
    options: {
      server: { type: 'string', default: process.env.GRASPD_SERVER || '127.0.0.1:50051' },
      r: { type: 'string' },
      seed: { type: 'string' },
      restarts: { type: 'string' },
      help: { type: 'boolean', short: 'h' },
    },
  });
  if (values.help) {
    console.log(USAGE);
    process.exit(0);
  }
  if (positionals.length !== 1) throw new Error(`expected one MESH\n${USAGE}`);
  const number = (name, integer) => {
    if (values[name] === undefined) return undefined;
    const v = Number(values[name]);
    if (values[name].trim() === '' || !Number.isFinite(v) || (integer && !Number.isInteger(v))) {
      throw new Error(`--${name} ${values[name]}: not ${integer ? 'an integer' : 'a number'}`);
    }
    return v;
  };
  number('seed', true); // validated here, sent as a string (uint64, exact)
  return {
    server: values.server,
    mesh: positionals[0],
    r: number('r', false),
    seed: values.seed,
    restarts: number('restarts', true),
  };
}

const fixed = (x, digits) => x.toFixed(digits);
const g6 = (x) => String(Number(x.toPrecision(6))); // like printf's %.6g (but 1e-7, not 1e-07)

function graspSummary(g) {
  const closed = g.force_closed ? 'force-closed' : 'not force-closed';
  const theta = (g.theta >= 0 ? '+' : '') + fixed(g.theta, 6);
  return `Q ${fixed(g.q, 6)}  R ${fixed(g.reachability, 4)}  theta ${theta}  ${closed}`;
}

function printLevel(u) {
  console.log(
    `run ${u.run} level ${u.level}/${u.num_levels - 1}  faces ${String(u.level_faces).padStart(7)}  ` +
      `grasp [${u.grasp.faces.join(' ')}]  ${graspSummary(u.grasp)}`,
  );
}

async function main() {
  const args = parse();
  const client = new GraspdClient(args.server, { timeoutMs: 300000 });
  let result;
  try {
    const upload = await client.uploadFile(args.mesh);
    console.log(
      `mesh ${args.mesh}: id ${upload.mesh_id}, ${upload.stats.faces} faces, ${upload.stats.vertices} vertices` +
        (upload.already_present ? ' (already on the server)' : ''),
    );
    const parameters = args.r === undefined ? {} : { reach_bound: args.r };
    // By path: hashed locally, planned by id (uploaded again only if the server lost it).
    ({ result } = await client.plan(args.mesh, {
      parameters,
      restarts: args.restarts,
      seed: args.seed,
      onLevel: printLevel,
    }));
  } finally {
    client.close();
  }
  const b = result.best;
  console.log(
    `best run ${result.best_run}: faces ${b.faces.join(' ')}  ${graspSummary(b)}  ` +
      `(build ${fixed(result.build_seconds, 3)} s, solve ${fixed(result.solve_seconds, 3)} s)`,
  );
  b.contacts_original.forEach((p, i) => {
    const n = b.normals[i];
    console.log(
      `  contact (${g6(p.x)}, ${g6(p.y)}, ${g6(p.z)}) file units, ` +
        `inward normal (${fixed(n.x, 4)}, ${fixed(n.y, 4)}, ${fixed(n.z, 4)})`,
    );
  });
}

main().catch((err) => {
  if (err instanceof GraspdError) console.error(`plan_grasp.js: ${err.code}: ${err.details}`);
  else console.error(`plan_grasp.js: ${err.message}`);
  process.exit(1);
});
