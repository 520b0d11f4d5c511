# Development: one small replica in namespace graspd-dev, the locally built image
# (localhost/graspd:dev, docker/), no autoscaler and no disruption budget (a budget over a
# single replica would block every node drain). `kubectl apply -k deploy/overlays/dev`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: graspd-dev
resources:
  - namespace.yaml
  - ../../base
labels:
  - pairs:
      app.kubernetes.io/instance: graspd-dev
    includeSelectors: false
    includeTemplates: true
images:
  - name: localhost/graspd
    newTag: dev
configMapGenerator:
  - name: graspd-flags
    behavior: merge
    literals:
      - GRASPD_WORKERS=1
      - GRASPD_QUEUE=8
      - GRASPD_CACHE_BYTES=134217728     # 128 MiB
      - GRASPD_MESH_BYTES=67108864       # 64 MiB
      - GRASPD_MAX_UPLOAD_BYTES=16777216 # 16 MiB
      - GRASPD_MAX_FACES=300000          # measured: 278 k faces = 2.0 s build, 140 MB peak
      - GRASPD_REDIS_MAX_ENTRY_BYTES=16777216  # = max_upload_bytes; Redis has 128 MB here
  - name: graspd-redis-config
    behavior: merge
    literals:
      - REDIS_MAXMEMORY=128mb
patches:
  # Memory: 192 MiB of LRUs + one build at 300 k faces (~135 MiB) + 2 x 16 MiB uploads
  # + 64 MiB baseline = ~420 MiB, plus margin. CPU: 1 worker; the limit leaves headroom for
  # gRPC and the probes.
  - target:
      kind: Deployment
      name: graspd
    patch: |-
      apiVersion: apps/v1
      kind: Deployment
      metadata:
        name: graspd
      spec:
        replicas: 1
        template:
          spec:
            containers:
              - name: graspd
                resources:
                  requests:
                    cpu: 500m
                    memory: 640Mi
                  limits:
                    cpu: 1500m
                    memory: 640Mi
  - target:
      kind: Deployment
      name: graspd-redis
    patch: |-
      apiVersion: apps/v1
      kind: Deployment
      metadata:
        name: graspd-redis
      spec:
        template:
          spec:
            containers:
              - name: redis
                resources:
                  requests:
                    cpu: 50m
                    memory: 192Mi
                  limits:
                    cpu: 500m
                    memory: 192Mi
  - patch: |-
      $patch: delete
      apiVersion: autoscaling/v2
      kind: HorizontalPodAutoscaler
      metadata:
        name: graspd
  - patch: |-
      $patch: delete
      apiVersion: policy/v1
      kind: PodDisruptionBudget
      metadata:
        name: graspd
