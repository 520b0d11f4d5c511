# graspd base: the planner (Deployment, two Services, HPA, PDB, flags) and its shared Redis
# cache. Not meant to be applied as is: use an overlay (deploy/overlays/dev or prod), which
# sets the namespace, the image and the sizes. See deploy/README.md.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization

# On every object (and the pod templates), never in selectors: selectors are immutable and
# are spelled out in each resource (app.kubernetes.io/name + component).
labels:
  - pairs:
      app.kubernetes.io/part-of: graspd
      app.kubernetes.io/managed-by: kustomize
    includeSelectors: false
    includeTemplates: true

resources:
  - graspd-deployment.yaml
  - graspd-services.yaml
  - graspd-hpa.yaml
  - graspd-pdb.yaml
  - redis.yaml

# graspd's flags, one key per flag, expanded into the container's args as $(GRASPD_...).
# Generated ConfigMaps get a content-hash suffix, so changing a flag here or in an overlay
# (behavior: merge) rolls the Deployment; a key an overlay forgets keeps the value below.
# The memory limit in graspd-deployment.yaml is derived from these values: change them
# together (scripts/validate-deploy.sh checks that the flags fit the limit).
configMapGenerator:
  - name: graspd-flags
    literals:
      - GRASPD_WORKERS=2                 # = requests.cpu (the default would be the node's cores)
      - GRASPD_QUEUE=16
      - GRASPD_CACHE_BYTES=536870912     # 512 MiB of built hierarchies
      - GRASPD_MESH_BYTES=268435456      # 256 MiB of decoded meshes
      - GRASPD_MAX_UPLOAD_BYTES=67108864 # 64 MiB
      - GRASPD_MAX_INLINE_BYTES=4194304  # 4 MiB
      - GRASPD_MAX_FACES=1200000         # measured: 1.1 M faces = 11.3 s build, 520 MB peak
      - GRASPD_GRACE_SECONDS=10
      - GRASPD_REDIS=graspd-redis:6379   # a cache, not a dependency: graspd serves without it
      - GRASPD_REDIS_TTL_SECONDS=86400
      - GRASPD_REDIS_MAX_ENTRY_BYTES=67108864  # = max_upload_bytes: every upload fits
      - GRASPD_REDIS_TIMEOUT_MS=200
      - GRASPD_METRICS_ADDRESS=0.0.0.0:9090  # GET /metrics; = the metrics containerPort
  - name: graspd-redis-config
    literals:
      - REDIS_MAXMEMORY=768mb            # dataset cap; the container limit is 1 GiB
