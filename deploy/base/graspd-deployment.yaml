# The planner. Stateless: meshes and hierarchies are cached per replica (byte-bounded LRUs),
# and behind those in Redis (--redis), shared by all replicas: any replica can serve any
# request, a replica without a mesh or hierarchy fetches it from Redis, and only when Redis
# lacks it too does the client re-upload (NOT_FOUND) or the replica build. Redis being down
# only costs that work: graspd connects lazily and bounds every Redis call (--redis_timeout_ms).
#
# Sizing (bench/README.md, 2-core Debian 12 machine):
#   CPU     A plan of the bunny is ~36 ms of one core (29 ms/plan server CPU at saturation);
#           each of --workers solver threads saturates one core, so requests.cpu = workers
#           (2 here: ~55-65 plans/s per replica at 100 %). --workers must be set explicitly:
#           its default is the node's core count, not the container's share. The limit keeps
#           one core of headroom above the workers for gRPC I/O, uploads (hash + parse run
#           outside the pool) and, above all, the health probes: a pod throttled at exactly
#           `workers` cores answers probes late under full load and gets restarted.
#   Memory  Worst case at one moment = both LRUs full (cache_bytes + mesh_bytes = 768 MiB)
#           + one hierarchy build per worker at the largest allowed mesh (peak RSS 520 MB for
#           1.1 M faces, ~470 B/face; --max_faces 1.2 M -> ~540 MiB each, x2 workers)
#           + two uploads in flight (2 x 64 MiB) + ~64 MiB process baseline = ~2.0 GiB;
#           the limit adds ~25 % for allocator fragmentation. Requests = limits for memory:
#           a pod above its request is the first evicted under node pressure, and memory
#           cannot be throttled, only OOM-killed. A typical 70 k-face mesh needs ~60 MB to
#           build and 18 MB to keep, so the caches hold dozens of such meshes.
#   Faces   --max_faces 1.2 M (server default 5 M) bounds both the memory above and the
#           longest build: a build is not cancellable, 1.1 M faces took 11.3 s.
#
# Termination (terminationGracePeriodSeconds = 45):
#   preStop sleep 5 s      the pod keeps serving while its removal from the Endpoints /
#                          DNS reaches kube-proxy and clients (graspd itself refuses new
#                          calls the moment it gets SIGTERM)
#   + --grace_seconds 10   SIGTERM: health NOT_SERVING, new calls UNAVAILABLE ("draining:
#                          retry", clients retry on another replica), in-flight calls run on
#   + 20 s                 after the grace, calls are cancelled; a solver stops within one
#                          hill-climbing step but a hierarchy build runs to its end (11.3 s
#                          measured at 1.1 M faces; x1.8 for a slower or contended core)
#   + 10 s margin          process exit, then exit 0.
#   Requests longer than --grace_seconds are cut at a drain; clients see CANCELLED/UNAVAILABLE
#   and retry. scripts/validate-deploy.sh checks the period exceeds preStop + grace.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
spec:
  # No `replicas`: the HorizontalPodAutoscaler owns it (a value here would reset the
  # replica count on every `kubectl apply`). The dev overlay, which has no HPA, sets it.
  revisionHistoryLimit: 5
  minReadySeconds: 5
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0      # a new pod must be ready before an old one starts draining
  selector:
    matchLabels:
      app.kubernetes.io/name: graspd
      app.kubernetes.io/component: planner
  template:
    metadata:
      labels:
        app.kubernetes.io/name: graspd
        app.kubernetes.io/component: planner
      # Prometheus' kubernetes_sd pod discovery (the common relabelling on these annotations)
      # scrapes GET /metrics on the metrics port: plaintext HTTP, no token (--metrics_address).
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      automountServiceAccountToken: false   # graspd never talks to the API server
      enableServiceLinks: false             # no *_SERVICE_HOST env next to our GRASPD_* flags
      terminationGracePeriodSeconds: 45     # see the header
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      affinity:
        podAntiAffinity:
          preferredDuringSchedulingIgnoredDuringExecution:
            - weight: 100
              podAffinityTerm:
                topologyKey: kubernetes.io/hostname
                labelSelector:
                  matchLabels:
                    app.kubernetes.io/name: graspd
                    app.kubernetes.io/component: planner
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: topology.kubernetes.io/zone
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: graspd
              app.kubernetes.io/component: planner
      containers:
        - name: graspd
          image: localhost/graspd:dev
          imagePullPolicy: IfNotPresent
          command: ["/usr/local/bin/graspd"]
          # $(VAR) is expanded by the kubelet from envFrom below (deploy/base/kustomization.yaml).
          args:
            - --address=0.0.0.0:50051
            - --workers=$(GRASPD_WORKERS)
            - --queue=$(GRASPD_QUEUE)
            - --cache_bytes=$(GRASPD_CACHE_BYTES)
            - --mesh_bytes=$(GRASPD_MESH_BYTES)
            - --max_upload_bytes=$(GRASPD_MAX_UPLOAD_BYTES)
            - --max_inline_bytes=$(GRASPD_MAX_INLINE_BYTES)
            - --max_faces=$(GRASPD_MAX_FACES)
            - --grace_seconds=$(GRASPD_GRACE_SECONDS)
            - --redis=$(GRASPD_REDIS)
            - --redis_ttl_seconds=$(GRASPD_REDIS_TTL_SECONDS)
            - --redis_max_entry_bytes=$(GRASPD_REDIS_MAX_ENTRY_BYTES)
            - --redis_timeout_ms=$(GRASPD_REDIS_TIMEOUT_MS)
            - --metrics_address=$(GRASPD_METRICS_ADDRESS)
          envFrom:
            - configMapRef:
                name: graspd-flags
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics           # Prometheus text on GET /metrics (the pod annotations)
              containerPort: 9090
              protocol: TCP
          # Native gRPC probes (grpc.health.v1.Health/Check, Kubernetes >= 1.24). graspd
          # listens within ~1 s of start and builds nothing up front, so the startup probe
          # only covers a slow container start (up to 30 s) before liveness takes over.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 1
            timeoutSeconds: 2
            failureThreshold: 30
          # Readiness asks for the service by name: NOT_SERVING from the first moment of a
          # drain, so the pod leaves the Endpoints even if the preStop sleep was skipped.
          readinessProbe:
            grpc:
              port: 50051
              service: graspd.v1.GraspPlanner
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          # Liveness asks for the whole server (""). Health is answered on gRPC's own threads,
          # not the solver pool, so long builds and a full queue do not fail it; 3 x 10 s
          # lets a CPU-starved pod recover before it is restarted.
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            preStop:
              sleep:            # native sleep action (Kubernetes >= 1.30): no shell in the image
                seconds: 5
          resources:
            requests:
              cpu: "2"
              memory: 2560Mi
            limits:
              cpu: "3"
              memory: 2560Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
