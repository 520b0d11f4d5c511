#!/usr/bin/env node
'use strict';
// Plans a grasp on a mesh with graspd and prints every refined level as it arrives.
//
//   node plan_grasp.js [--server HOST:PORT] MESH [--r R] [--reach strict|paper] [--seed S] [--restarts N]
//                      [--budget SECONDS] [--budget-evals N]
//
// --server defaults to $GRASPD_SERVER, else 127.0.0.1:50051. --r is the reachability bound in
// normalised units (the mesh fits the unit ball); a grasp is "reachable" when R <= r. --reach
// strict (the server's default) returns the best reachable grasp found on level 0, paper the
// hill climb's end as it is. A warning from the server (e.g. that no reachable grasp was found)
// goes to stderr. Exits 1 with the server's message on error.
//
// With --budget (wall time) and/or --budget-evals (exact Q evaluations; the same seed then gives
// the same answer) the server runs as many runs as the budget buys instead of --restarts: the
// example prints one line per new best grasp instead of the levels, then what the budget bought.

const path = require('node:path');
const { parseArgs } = require('node:util');
const { GraspdClient, GraspdError } = require(path.join(__dirname, '..', 'lib', 'graspd_client.js'));

const USAGE =
  'usage: plan_grasp.js [--server HOST:PORT] MESH [--r R] [--reach strict|paper] [--seed S] [--restarts N] ' +
  '[--budget SECONDS] [--budget-evals N]';

function parse() {
  const { values, positionals } = parseArgs({
    allowPositionals: true,
    options: {
      server: { type: 'string', default: process.env.GRASPD_SERVER || '127.0.0.1:50051' },
      r: { type: 'string' },
      reach: { type: 'string' },
      seed: { type: 'string' },
      restarts: { type: 'string' },
      budget: { type: 'string' },
      'budget-evals': { type: 'string' },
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
    reach: values.reach, // 'strict' | 'paper', checked by the client
    seed: values.seed,
    restarts: number('restarts', true),
    budgetSeconds: number('budget', false),
    budgetEvaluations: number('budget-evals', true),
  };
}

const fixed = (x, digits) => x.toFixed(digits);
const g6 = (x) => String(Number(x.toPrecision(6))); // like printf's %.6g (but 1e-7, not 1e-07)

function graspSummary(g) {
  const reach = g.reachable ? 'reachable' : 'unreachable';
  const closed = g.force_closed ? 'force-closed' : 'not force-closed';
  const theta = (g.theta >= 0 ? '+' : '') + fixed(g.theta, 6);
  return `Q ${fixed(g.q, 6)}  R ${fixed(g.reachability, 4)}  theta ${theta}  ${reach}  ${closed}`;
}

function printLevel(u) {
  console.log(
    `run ${u.run} level ${u.level}/${u.num_levels - 1}  faces ${String(u.level_faces).padStart(7)}  ` +
      `grasp [${u.grasp.faces.join(' ')}]  ${graspSummary(u.grasp)}`,
  );
}

/** 'INIT_METHOD_COARSE_BEST' -> 'coarse', 'INIT_METHOD_RANDOM' -> 'random' (as --init names). */
const startName = (start) =>
  start === 'INIT_METHOD_COARSE_BEST' ? 'coarse' : String(start).replace(/^INIT_METHOD_/, '').toLowerCase();

function printBest(u) {
  console.log(
    `new best: run ${u.run} start ${startName(u.start)}  grasp [${u.grasp.faces.join(' ')}]  ` +
      `${graspSummary(u.grasp)}  at ${fixed(u.elapsed_seconds, 3)} s, ${u.evaluations} evaluations`,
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
    if (args.reach !== undefined) parameters.reach_mode = args.reach;
    const budget = {};
    if (args.budgetSeconds !== undefined) budget.seconds = args.budgetSeconds;
    if (args.budgetEvaluations !== undefined) budget.evaluations = args.budgetEvaluations;
    const withBudget = Object.keys(budget).length > 0;
    // By path: hashed locally, planned by id (uploaded again only if the server lost it).
    ({ result } = await client.plan(args.mesh, {
      parameters,
      restarts: args.restarts,
      seed: args.seed,
      onLevel: withBudget ? undefined : printLevel,
      budget: withBudget ? budget : undefined,
      onBest: printBest,
      // The deadline must outlast a time budget, or the call fails instead of answering.
      timeoutMs: Math.max(300000, ((args.budgetSeconds || 0) + 60) * 1000),
    }));
  } finally {
    client.close();
  }
  if (result.budget) {
    const r = result.budget;
    console.log(
      `budget: ${r.runs} runs (${r.discarded_runs} discarded), ${r.evaluations} evaluations ` +
        `(${r.coarse_evaluations} coarse), ${fixed(r.seconds, 3)} s`,
    );
  }
  const b = result.best;
  console.log(
    `best run ${result.best_run}: faces ${b.faces.join(' ')}  ${graspSummary(b)}  ` +
      `(build ${fixed(result.build_seconds, 3)} s, solve ${fixed(result.solve_seconds, 3)} s)`,
  );
  if (result.warning) console.error(`plan_grasp.js: warning: ${result.warning}`);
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
