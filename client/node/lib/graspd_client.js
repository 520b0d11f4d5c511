'use strict';
/**
 * Promise-based Node.js client for graspd (graspd.v1.GraspPlanner, proto/graspd/v1/graspd.proto).
 *
 * Units and frames are the proto's: positions in `*_normalized` fields are in the normalised
 * frame (the mesh's used vertices have mean 0 and the farthest is at distance 1, "normalised
 * units"); `*_original` fields are in the uploaded file's own frame and length unit. Normals are
 * inward unit vectors, identical in both frames. Q, R, r (reach_bound), theta and the centre of
 * mass are always in the normalised frame. Face indices are 0-based triangles of the level a
 * message names (level 0 = the input mesh, in file order after fan triangulation).
 *
 * Messages are plain objects with the proto's field names (snake_case, `keepCase`), unset
 * scalars at their defaults, enums as their names (e.g. 'MESH_FORMAT_OBJ', 'SERVING'), bytes as
 * Buffers, and 64-bit integers (int64/uint64: MeshStats counts, Evaluations counts, seeds) as
 * decimal strings so that no seed loses precision; use Number(x) for the counts.
 * A set oneof is also named by a virtual field, e.g. response.update === 'result'.
 */

const crypto = require('node:crypto');
const fs = require('node:fs');
const fsp = require('node:fs/promises');
const path = require('node:path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

/** The repository's proto/ directory, found relative to this file (client/node/lib/). */
const DEFAULT_PROTO_DIR = path.resolve(__dirname, '..', '..', '..', 'proto');
/** Upload chunk size: 64 KiB. */
const CHUNK_BYTES = 64 * 1024;
/** Default deadline of every call, milliseconds. */
const DEFAULT_TIMEOUT_MS = 120000;

const LOADER_OPTIONS = {
  keepCase: true, // field names exactly as in the .proto
  longs: String, // int64/uint64 as decimal strings (exact)
  enums: String, // enum values as their names
  bytes: Buffer,
  defaults: true, // unset scalars and repeated fields present with their defaults
  oneofs: true, // a virtual field names the set member of each oneof
};

const CODE_NAMES = Object.fromEntries(Object.entries(grpc.status).map(([name, code]) => [code, name]));

/**
 * The one error type the client rejects with for gRPC failures (and for misuse it detects
 * itself, with code 'INVALID_ARGUMENT' and grpcCode 3). Reading a mesh file rejects with
 * Node's own error instead (err.code 'ENOENT', ...), before anything is sent.
 */
class GraspdError extends Error {
  /**
   * @param {string} code gRPC status code name, e.g. 'NOT_FOUND', 'INVALID_ARGUMENT'.
   * @param {string} details the server's message (or the client's, for local checks).
   * @param {{grpcCode?: number, metadata?: object, cause?: Error}} [extra]
   */
  constructor(code, details, extra = {}) {
    super(`${code}: ${details}`, extra.cause ? { cause: extra.cause } : undefined);
    this.name = 'GraspdError';
    /** Status code name ('NOT_FOUND', ...). */
    this.code = code;
    /** Numeric gRPC status code. */
    this.grpcCode = extra.grpcCode !== undefined ? extra.grpcCode : grpc.status[code];
    /** The server's message, unprefixed. */
    this.details = details;
    /** Trailing metadata of the failed call, if any. */
    this.metadata = extra.metadata;
  }

  /** Wraps a grpc-js ServiceError (anything with a numeric .code). */
  static fromGrpc(err) {
    if (err instanceof GraspdError) return err;
    if (err && typeof err.code === 'number') {
      return new GraspdError(CODE_NAMES[err.code] || `CODE_${err.code}`, err.details || err.message, {
        grpcCode: err.code,
        metadata: err.metadata,
        cause: err,
      });
    }
    return new GraspdError('UNKNOWN', String((err && err.message) || err), { cause: err });
  }
}

const FORMAT_BY_NAME = {
  auto: 'MESH_FORMAT_UNSPECIFIED',
  obj: 'MESH_FORMAT_OBJ',
  ply: 'MESH_FORMAT_PLY',
  stl: 'MESH_FORMAT_STL',
  off: 'MESH_FORMAT_OFF',
  gltf: 'MESH_FORMAT_GLTF',
  glb: 'MESH_FORMAT_GLB',
};
const INIT_BY_NAME = {
  random: 'INIT_METHOD_RANDOM',
  kmeans: 'INIT_METHOD_KMEANS',
  given: 'INIT_METHOD_GIVEN',
  coarse: 'INIT_METHOD_COARSE_BEST',
};
const REACH_BY_NAME = {
  strict: 'REACH_MODE_STRICT',
  paper: 'REACH_MODE_PAPER',
};
const CONTACT_MODEL_BY_NAME = {
  point: 'CONTACT_MODEL_POINT',
  soft: 'CONTACT_MODEL_SOFT_FINGER',
  soft_finger: 'CONTACT_MODEL_SOFT_FINGER',
};

/** The contact-model enum field of SolverParameters / GraspQualityParameters, by name. */
function withContactModel(parameters) {
  if (parameters && parameters.contact_model !== undefined) {
    parameters.contact_model = enumValue(parameters.contact_model, CONTACT_MODEL_BY_NAME, 'CONTACT_MODEL_', 'contact_model');
  }
  return parameters;
}

/**
 * Maps a short name ('kmeans'), a full name ('INIT_METHOD_KMEANS'; both case-insensitive) or a
 * number to an enum value; unset is UNSPECIFIED. An unknown name throws INVALID_ARGUMENT (the
 * loader would silently send UNSPECIFIED); a number is sent as it is (the server checks it).
 */
function enumValue(value, shortNames, enumPrefix, what) {
  if (value === undefined || value === null || value === '') return `${enumPrefix}UNSPECIFIED`;
  if (typeof value === 'number') return value;
  const s = String(value);
  if (Object.hasOwn(shortNames, s.toLowerCase())) return shortNames[s.toLowerCase()];
  const full = s.toUpperCase();
  if (full === `${enumPrefix}UNSPECIFIED` || Object.values(shortNames).includes(full)) return full;
  throw new GraspdError(
    'INVALID_ARGUMENT',
    `${what} ${JSON.stringify(value)} is not one of ${Object.keys(shortNames).join(', ')}`,
  );
}

function sha256Hex(buffer) {
  return crypto.createHash('sha256').update(buffer).digest('hex');
}

async function sha256File(filePath) {
  const hash = crypto.createHash('sha256');
  for await (const chunk of fs.createReadStream(filePath, { highWaterMark: CHUNK_BYTES })) {
    hash.update(chunk);
  }
  return hash.digest('hex');
}

/** Field names of a message type of the loaded package definition. */
function fieldNames(packageDefinition, typeName) {
  return new Set(packageDefinition[typeName].type.field.map((f) => f.name));
}

/**
 * A client of one graspd server. Every method returns a promise; gRPC failures reject with
 * GraspdError. One channel is shared by the planner and the health service.
 */
class GraspdClient {
  /**
   * @param {string} address 'host:port', e.g. '127.0.0.1:50051'.
   * @param {object} [options]
   * @param {number} [options.timeoutMs=120000] default deadline of each call, ms (0: none).
   * @param {grpc.ChannelCredentials} [options.credentials] default: insecure, or TLS from the
   *   options below.
   * @param {boolean} [options.tls=false] TLS (implied by rootCerts or certChain).
   * @param {Buffer} [options.rootCerts] PEM of the CA to trust (default: the system's).
   * @param {Buffer} [options.privateKey] PEM client key for mutual TLS, with certChain.
   * @param {Buffer} [options.certChain] PEM client certificate chain for mutual TLS.
   * @param {string} [options.token] sent as 'authorization: Bearer <token>' metadata on every
   *   call (graspd --auth_token_file); see readTokenFile.
   * @param {string} [options.protoDir] directory holding graspd/v1/graspd.proto and
   *   grpc/health/v1/health.proto; default: the repository's proto/.
   * @param {object} [options.channelOptions] extra grpc-js channel options.
   */
  constructor(address, options = {}) {
    const {
      timeoutMs = DEFAULT_TIMEOUT_MS,
      tls = false,
      rootCerts = null,
      privateKey = null,
      certChain = null,
      token = '',
      protoDir = DEFAULT_PROTO_DIR,
      channelOptions = {},
    } = options;
    if (!privateKey !== !certChain) {
      throw new GraspdError('INVALID_ARGUMENT', 'privateKey and certChain go together (mutual TLS)');
    }
    const credentials =
      options.credentials ||
      (tls || rootCerts || certChain
        ? grpc.credentials.createSsl(rootCerts, privateKey, certChain)
        : grpc.credentials.createInsecure());
    // Metadata, not call credentials: grpc-js sends those only over TLS, and graspd also
    // accepts tokens on plaintext ports (e.g. behind a TLS-terminating proxy).
    this._token = token;
    this.address = address;
    this.timeoutMs = timeoutMs;
    const packageDefinition = protoLoader.loadSync(
      ['graspd/v1/graspd.proto', 'grpc/health/v1/health.proto'],
      { ...LOADER_OPTIONS, includeDirs: [protoDir] },
    );
    const loaded = grpc.loadPackageDefinition(packageDefinition);
    this._solverFields = fieldNames(packageDefinition, 'graspd.v1.SolverParameters');
    this._qualityFields = fieldNames(packageDefinition, 'graspd.v1.GraspQualityParameters');
    this._budgetFields = fieldNames(packageDefinition, 'graspd.v1.PlanBudget');
    this._certifyFields = fieldNames(packageDefinition, 'graspd.v1.CertifyOptions');
    this._planner = new loaded.graspd.v1.GraspPlanner(address, credentials, channelOptions);
    this._health = new loaded.grpc.health.v1.Health(address, credentials, {
      channelOverride: this._planner.getChannel(),
    });
  }

  /**
   * The underlying grpc-js GraspPlanner client (same channel), for calls this wrapper does not
   * cover; its messages follow the same loader options.
   */
  get stub() {
    return this._planner;
  }

  /** The metadata of every call: the bearer token, if any. */
  _metadata() {
    const metadata = new grpc.Metadata();
    if (this._token) metadata.set('authorization', `Bearer ${this._token}`);
    return metadata;
  }

  /** Call options with a deadline of `timeoutMs` (this.timeoutMs when undefined; 0: none). */
  _callOptions(timeoutMs) {
    const ms = timeoutMs === undefined ? this.timeoutMs : timeoutMs;
    return ms && Number.isFinite(ms) ? { deadline: new Date(Date.now() + ms) } : {};
  }

  _unary(client, method, request, timeoutMs) {
    return new Promise((resolve, reject) => {
      client[method](request, this._metadata(), this._callOptions(timeoutMs), (err, response) => {
        if (err) reject(GraspdError.fromGrpc(err));
        else resolve(response);
      });
    });
  }

  /**
   * Checks parameter names against the proto so that a typo fails instead of silently taking
   * the default. `ignored` names are accepted and dropped. `what` names the object in errors.
   */
  _pickParameters(parameters, allowed, typeName, ignored = new Set(), what = 'parameters') {
    if (parameters === undefined || parameters === null) return undefined;
    if (typeof parameters !== 'object') {
      throw new GraspdError('INVALID_ARGUMENT', `${what} must be an object (${typeName})`);
    }
    const out = {};
    for (const [key, value] of Object.entries(parameters)) {
      if (allowed.has(key)) {
        // A bigint (an int64 such as max_candidates_per_step) goes as a decimal string.
        if (value !== undefined && value !== null) out[key] = typeof value === 'bigint' ? value.toString() : value;
      } else if (!ignored.has(key)) {
        throw new GraspdError(
          'INVALID_ARGUMENT',
          `unknown ${what === 'parameters' ? 'parameter' : `${what} field`} "${key}" ` +
            `(fields of ${typeName}: ${[...allowed].join(', ')})`,
        );
      }
    }
    return out;
  }

  /**
   * Streams bytes (a Buffer or an async iterable of Buffers) to UploadMesh, honouring
   * back-pressure. Resolves to the UploadMeshResponse.
   */
  _upload(source, metadata, timeoutMs) {
    return new Promise((resolve, reject) => {
      let settled = false;
      let pendingWrite = null; // resolves a write waiting for 'drain'
      const call = this._planner.UploadMesh(this._metadata(), this._callOptions(timeoutMs), (err, response) => {
        settled = true;
        if (pendingWrite) pendingWrite(); // let the writer loop see `settled` and stop reading
        if (err) reject(GraspdError.fromGrpc(err));
        else resolve(response);
      });
      const write = (message) =>
        new Promise((ok) => {
          if (settled || call.write(message)) return ok();
          pendingWrite = ok;
          call.once('drain', () => {
            pendingWrite = null;
            ok();
          });
        });
      (async () => {
        await write({ metadata });
        if (Buffer.isBuffer(source)) {
          for (let offset = 0; offset < source.length && !settled; offset += CHUNK_BYTES) {
            await write({ chunk: source.subarray(offset, offset + CHUNK_BYTES) });
          }
        } else {
          for await (const chunk of source) {
            if (settled) break;
            await write({ chunk });
          }
        }
        if (!settled) call.end();
      })().catch((err) => {
        call.cancel();
        if (!settled) {
          settled = true;
          reject(err); // e.g. a read error of the file: Node's own error (err.code 'EIO', ...)
        }
      });
    });
  }

  static _checkId(response, expected) {
    if (response.mesh_id !== expected) {
      throw new GraspdError(
        'DATA_LOSS',
        `server returned mesh id ${response.mesh_id} but the SHA-256 of the bytes sent is ${expected}`,
      );
    }
    return response;
  }

  /**
   * Uploads a mesh file (streamed in 64 KiB chunks).
   * @param {string} filePath
   * @param {{format?: string, timeoutMs?: number}} [options] format: 'obj' | 'ply' | 'stl' |
   *   'off' | 'gltf' | 'glb' | 'auto' or a MeshFormat name; default: guessed from the extension.
   * @returns {Promise<{mesh_id: string, stats: object, already_present: boolean}>} mesh_id is
   *   the lower-case hex SHA-256 of the file (checked against a local hash); stats are in the
   *   file's frame and unit (MeshStats).
   */
  async uploadFile(filePath, { format, timeoutMs } = {}) {
    const formatValue = enumValue(format, FORMAT_BY_NAME, 'MESH_FORMAT_', 'format');
    const { size } = await fsp.stat(filePath);
    const hash = crypto.createHash('sha256');
    async function* chunks() {
      for await (const chunk of fs.createReadStream(filePath, { highWaterMark: CHUNK_BYTES })) {
        hash.update(chunk);
        yield chunk;
      }
    }
    const response = await this._upload(
      chunks(),
      { file_name: path.basename(filePath), total_bytes: size, format: formatValue },
      timeoutMs,
    );
    return GraspdClient._checkId(response, hash.digest('hex'));
  }

  /**
   * Uploads a mesh held in memory.
   * @param {Buffer} buffer the whole file.
   * @param {{fileName?: string, format?: string, timeoutMs?: number}} [options] fileName is used
   *   by the server only to guess the format (e.g. 'part.stl') and in logs.
   * @returns {Promise<{mesh_id: string, stats: object, already_present: boolean}>}
   */
  async uploadBytes(buffer, { fileName = '', format, timeoutMs } = {}) {
    if (!Buffer.isBuffer(buffer)) buffer = Buffer.from(buffer);
    const formatValue = enumValue(format, FORMAT_BY_NAME, 'MESH_FORMAT_', 'format');
    const response = await this._upload(
      buffer,
      { file_name: fileName, total_bytes: buffer.length, format: formatValue },
      timeoutMs,
    );
    return GraspdClient._checkId(response, sha256Hex(buffer));
  }

  /**
   * Resolves a mesh argument to its id and a function that uploads it.
   * mesh: a file path, a Buffer, or {meshId} for a mesh already on the server (not re-uploadable),
   * optionally {meshId|path|buffer, fileName, format}.
   */
  async _meshRef(mesh, { format, fileName, timeoutMs } = {}) {
    if (Buffer.isBuffer(mesh) || mesh instanceof Uint8Array) {
      const buffer = Buffer.from(mesh.buffer, mesh.byteOffset, mesh.byteLength);
      return {
        meshId: sha256Hex(buffer),
        upload: () => this.uploadBytes(buffer, { fileName, format, timeoutMs }),
      };
    }
    if (typeof mesh === 'string') {
      return {
        meshId: await sha256File(mesh),
        upload: () => this.uploadFile(mesh, { format, timeoutMs }),
      };
    }
    if (mesh && typeof mesh.meshId === 'string') return { meshId: mesh.meshId, upload: null };
    throw new GraspdError('INVALID_ARGUMENT', 'mesh must be a file path, a Buffer or {meshId}');
  }

  /**
   * Runs `attempt(meshId)`; on NOT_FOUND before anything was received, uploads the mesh and
   * runs it once more.
   */
  async _withUpload(mesh, meshOptions, attempt) {
    const ref = await this._meshRef(mesh, meshOptions);
    try {
      return { value: await attempt(ref.meshId), uploaded: false, meshId: ref.meshId };
    } catch (err) {
      if (!(err instanceof GraspdError) || err.code !== 'NOT_FOUND' || err.retryable === false || !ref.upload) {
        throw err;
      }
    }
    const uploaded = await ref.upload();
    return { value: await attempt(uploaded.mesh_id), uploaded: true, meshId: uploaded.mesh_id };
  }

  /**
   * Plans a grasp. Hashes the mesh locally (SHA-256), plans by id, and if the server does not
   * hold it (NOT_FOUND) uploads it and plans once more.
   *
   * @param {string|Buffer|{meshId: string}} mesh a file path, the file's bytes, or an id.
   * @param {object} [options]
   * @param {object} [options.parameters] SolverParameters with the proto's names, e.g.
   *   {contacts: 3, mu: 1, reach_bound: 0.5 (normalised units), coarsening_steps: 4,
   *   top_faces: 100, center_of_mass: {x, y, z} (normalised frame)}; unset: the paper's defaults.
   *   reach_mode: 'strict' (the default: the best level-0 grasp evaluated with R <= r;
   *   result.warning says when there was none) or 'paper' (the climb's end as it is), or a
   *   ReachMode name or number. max_moved_contacts (0..8, 0 = automatic) and
   *   max_candidates_per_step (int64: a number, decimal string or bigint) bound the work.
   *   contact_model: 'point' (the default, the paper's) or 'soft' (soft fingers, which also
   *   resist torsion about the normal up to torsional_friction, gamma: 0..1 normalised units,
   *   default 0.05, times the normal force; what a two-finger gripper, contacts: 2, needs), or a
   *   ContactModel name or number.
   * @param {number} [options.restarts] random restarts (default 1).
   * @param {number|string|bigint} [options.seed] uint64 seed (default 0).
   * @param {string} [options.init] 'random' | 'kmeans' | 'given' | 'coarse' (or an InitMethod
   *   name or number); default: 'given' when initialFaces is set, else 'random'. 'coarse'
   *   (INIT_METHOD_COARSE_BEST) runs once from each of a coarse level's best grasps found by an
   *   exhaustive search of it (the top level, or a finer one at small r; restarts is ignored).
   * @param {number[]} [options.initialFaces] level-0 faces of the initial grasp.
   * @param {(update: object) => void} [options.onLevel] called with each LevelUpdate as it
   *   arrives (grasp.faces index update.level); if it throws, the call is cancelled and plan
   *   rejects with that error.
   * @param {{seconds?: number, evaluations?: number|string|bigint}} [options.budget] plan
   *   within a budget (PlanBudget) instead of `restarts` runs: wall seconds (0..3600) and/or
   *   exact Q evaluations (int64, 0..1e9; the same seed then gives the same answer), at least
   *   one above 0 (0 = no limit of that kind). The server runs coarse-search starts first, then
   *   random ones; init must be unset, 'random' or 'given' and restarts unset or 1. Give the
   *   call a deadline (timeoutMs) longer than budget.seconds, or it rejects with
   *   DEADLINE_EXCEEDED instead of answering.
   * @param {(update: object) => void} [options.onBest] budget planning: called with each
   *   BestUpdate ({run, start, grasp, elapsed_seconds, evaluations}), a strictly better answer,
   *   as it arrives; if it throws, the call is cancelled and plan rejects with that error.
   * @param {number|boolean|{seconds?: number, nodes?: number|string|bigint}} [options.certify]
   *   certify the answer (CertifyOptions): after the solve, the server bounds the best Q of any
   *   reachable level-0 grasp within seconds (0..600) and/or search nodes (int64, 0..1e9; a node
   *   budget alone is reproducible); a number is seconds, true (or {}) the default 1 s.
   *   result.optimality then has {upper_bound, gap, exact, nodes, evaluations, seconds,
   *   from_certificate} (gap = (upper_bound - best.q) / upper_bound; exact: certified optimal),
   *   and a better reachable grasp the search evaluated is result.best (from_certificate).
   *   The deadline (timeoutMs) must cover the plan and this budget.
   * @param {(update: object) => void} [options.onBound] certification: called with each
   *   BoundUpdate ({upper_bound, incumbent_q, gap, nodes, evaluations, elapsed_seconds}) as the
   *   bound tightens (upper bounds never increase; the last one is result.optimality's); if it
   *   throws, the call is cancelled and plan rejects with that error.
   * @param {number} [options.timeoutMs] deadline of each Plan call, ms.
   * @param {AbortSignal} [options.signal] cancels the plan (rejects with CANCELLED).
   * @param {string} [options.format] mesh format for an upload ('obj', ...).
   * @param {string} [options.fileName] file name sent with an upload of a Buffer.
   * @returns {Promise<{result: object, updates: object[], bestUpdates: object[],
   *   boundUpdates: object[], uploaded: boolean, meshId: string}>} result is the PlanResult
   *   (result.best: the best grasp on level 0, faces of the input mesh, with reachable = R <= r;
   *   result.warning: '' unless the answer needs attention, e.g. no reachable grasp in strict
   *   mode; result.budget: the BudgetReport with a budget, else null; result.optimality: the
   *   Optimality with certify, else null); updates every LevelUpdate in arrival order;
   *   bestUpdates every BestUpdate in arrival order (empty without a budget; the last one is
   *   result.best); boundUpdates every BoundUpdate (empty without certify); uploaded whether the
   *   mesh had to be uploaded.
   */
  async plan(mesh, options = {}) {
    const {
      parameters,
      restarts,
      seed,
      init,
      initialFaces,
      onLevel,
      budget,
      onBest,
      certify,
      onBound,
      timeoutMs,
      signal,
      format,
      fileName,
    } = options;
    const solverParameters = withContactModel(this._pickParameters(parameters, this._solverFields, 'SolverParameters'));
    if (solverParameters && solverParameters.reach_mode !== undefined) {
      solverParameters.reach_mode = enumValue(solverParameters.reach_mode, REACH_BY_NAME, 'REACH_MODE_', 'reach_mode');
    }
    const request = {
      parameters: solverParameters,
      init_method: enumValue(init, INIT_BY_NAME, 'INIT_METHOD_', 'init'),
      initial_faces: initialFaces || [],
    };
    if (restarts !== undefined && restarts !== null) request.restarts = restarts;
    if (seed !== undefined && seed !== null) request.seed = typeof seed === 'bigint' ? seed.toString() : seed;
    // Sent whenever given, even {}: the server then says that neither limit is set.
    if (budget !== undefined && budget !== null) {
      request.budget = this._pickParameters(budget, this._budgetFields, 'PlanBudget', new Set(), 'budget');
    }
    if (certify !== undefined && certify !== null && certify !== false) {
      if (typeof certify === 'number') {
        request.certify = { seconds: certify };
      } else if (certify === true) {
        request.certify = {};
      } else {
        request.certify = this._pickParameters(certify, this._certifyFields, 'CertifyOptions', new Set(), 'certify');
      }
    }
    const { value, uploaded, meshId } = await this._withUpload(
      mesh,
      { format, fileName, timeoutMs },
      (id) => this._planOnce({ ...request, mesh_id: id }, { onLevel, onBest, onBound }, timeoutMs, signal),
    );
    return {
      result: value.result,
      updates: value.updates,
      bestUpdates: value.bestUpdates,
      boundUpdates: value.boundUpdates,
      uploaded,
      meshId,
    };
  }

  _planOnce(request, { onLevel, onBest, onBound }, timeoutMs, signal) {
    return new Promise((resolve, reject) => {
      if (signal && signal.aborted) {
        reject(new GraspdError('CANCELLED', 'plan aborted before it started'));
        return;
      }
      const updates = [];
      const bestUpdates = [];
      const boundUpdates = [];
      let result = null;
      let received = 0;
      let failed = null;
      const call = this._planner.Plan(request, this._metadata(), this._callOptions(timeoutMs));
      const onAbort = () => call.cancel();
      if (signal) signal.addEventListener('abort', onAbort, { once: true });
      const finish = (err, value) => {
        if (signal) signal.removeEventListener('abort', onAbort);
        if (err) reject(err);
        else resolve(value);
      };
      call.on('data', (response) => {
        received += 1;
        if (failed) return;
        if (result) {
          // The proto promises exactly one PlanResult, as the last message.
          failed = new GraspdError('INTERNAL', `Plan stream sent a ${response.update} after its PlanResult`);
          call.cancel();
          return;
        }
        const notify = (callback, message) => {
          if (!callback) return;
          try {
            callback(message);
          } catch (err) {
            failed = err;
            call.cancel();
          }
        };
        if (response.update === 'level_update') {
          updates.push(response.level_update);
          notify(onLevel, response.level_update);
        } else if (response.update === 'best_update') {
          bestUpdates.push(response.best_update);
          notify(onBest, response.best_update);
        } else if (response.update === 'bound_update') {
          boundUpdates.push(response.bound_update);
          notify(onBound, response.bound_update);
        } else if (response.update === 'result') {
          result = response.result;
        }
      });
      call.on('error', (err) => {
        if (failed) return finish(failed);
        const e = GraspdError.fromGrpc(err);
        if (received > 0) e.retryable = false; // only an immediate NOT_FOUND means "upload"
        finish(e);
      });
      call.on('end', () => {
        if (failed) return finish(failed);
        if (!result) return finish(new GraspdError('INTERNAL', 'Plan stream ended without a PlanResult'));
        finish(null, { result, updates, bestUpdates, boundUpdates });
      });
    });
  }

  /**
   * Scores a grasp given as level-0 faces (contacts at the face midpoints, inward normals),
   * uploading the mesh if the server does not hold it.
   *
   * @param {string|Buffer|{meshId: string}} mesh
   * @param {number[]} faces distinct level-0 face indices, one per contact (2..8).
   * @param {object} [parameters] GraspQualityParameters (mu, cone_edges, center_of_mass,
   *   torque_scale, alpha, reach_bound, contact_model 'point' | 'soft', torsional_friction);
   *   the search-only SolverParameters fields (contacts,
   *   coarsening_steps, top_faces, eta, adaptive, reach_mode, max_moved_contacts,
   *   max_candidates_per_step) are accepted and ignored, so the object given to plan() can be
   *   passed as is.
   * @param {{timeoutMs?: number, format?: string, fileName?: string}} [options]
   * @returns {Promise<{grasp: object, uploaded: boolean, meshId: string}>} grasp: q,
   *   reachability, theta, force_closed, contacts in both frames, normals.
   */
  async evaluate(mesh, faces, parameters, options = {}) {
    const ignored = new Set([...this._solverFields].filter((f) => !this._qualityFields.has(f)));
    const request = {
      parameters: withContactModel(this._pickParameters(parameters, this._qualityFields, 'GraspQualityParameters', ignored)),
    };
    const { value, uploaded, meshId } = await this._withUpload(mesh, options, (id) =>
      this._unary(this._planner, 'EvaluateGrasp', { ...request, faces: { mesh_id: id, faces } }, options.timeoutMs),
    );
    return { grasp: value.grasp, uploaded, meshId };
  }

  /**
   * Describes a stored mesh: {mesh_id, stats, hierarchies: [{coarsening_steps, top_faces,
   * level_faces}]}. Rejects with NOT_FOUND when the server does not hold it.
   * @param {string} meshId hex SHA-256.
   */
  getMesh(meshId, { timeoutMs } = {}) {
    return this._unary(this._planner, 'GetMesh', { mesh_id: meshId }, timeoutMs);
  }

  /**
   * grpc.health.v1 Check.
   * @param {string} [service=''] '' for the whole server, or e.g. 'graspd.v1.GraspPlanner'.
   * @returns {Promise<string>} 'SERVING', 'NOT_SERVING', 'UNKNOWN' or 'SERVICE_UNKNOWN'.
   */
  async health(service = '', { timeoutMs } = {}) {
    const response = await this._unary(this._health, 'Check', { service }, timeoutMs);
    return response.status;
  }

  /** Closes the channel; calls in flight are cancelled. */
  close() {
    this._health.close();
    this._planner.close();
  }
}

/**
 * The token of a token file: its first line that is neither empty nor a '#' comment, trimmed
 * (the format graspd --auth_token_file reads).
 */
function readTokenFile(file) {
  for (const line of fs.readFileSync(file, 'ascii').split('\n')) {
    const token = line.trim();
    if (token && !token.startsWith('#')) return token;
  }
  throw new GraspdError('INVALID_ARGUMENT', `the token file ${file} holds no token`);
}

module.exports = { GraspdClient, GraspdError, sha256Hex, sha256File, readTokenFile, DEFAULT_PROTO_DIR };
