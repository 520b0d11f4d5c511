# Production: namespace graspd, a released image, 3-12 replicas of 4 workers each with
# bigger caches, a disruption budget that keeps 2 serving. `kubectl apply -k deploy/overlays/prod`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: graspd
resources:
  - namespace.yaml
  - ../../base
labels:
  - pairs:
      app.kubernetes.io/instance: graspd-prod
    includeSelectors: false
    includeTemplates: true
# The released image (never :dev or :latest in prod; scripts/validate-deploy.sh checks):
# change newName/newTag per release, or `kustomize edit set image
# localhost/graspd=REGISTRY/graspd:TAG` in this directory if the kustomize CLI is at hand.
images:
  - name: localhost/graspd
    newName: registry.example.com/graspd/graspd
    newTag: "0.1.0"
configMapGenerator:
  - name: graspd-flags
    behavior: merge
    literals:
      - GRASPD_WORKERS=4
      - GRASPD_QUEUE=32
      - GRASPD_CACHE_BYTES=2147483648    # 2 GiB of built hierarchies
      - GRASPD_MESH_BYTES=1073741824     # 1 GiB of decoded meshes
  - name: graspd-redis-config
    behavior: merge
    literals:
      - REDIS_MAXMEMORY=3gb
patches:
  # Memory: 3 GiB of LRUs + 4 builds at 1.2 M faces (4 x ~540 MiB) + 2 x 64 MiB uploads
  # + 64 MiB baseline = ~5.3 GiB, plus ~25 % margin. CPU: requests = 4 workers, one core of
  # headroom in the limit.
  - target:
      kind: Deployment
      name: graspd
    patch: |-
      apiVersion: apps/v1
      kind: Deployment
      metadata:
        name: graspd
      spec:
        template:
          spec:
            containers:
              - name: graspd
                resources:
                  requests:
                    cpu: "4"
                    memory: 6656Mi
                  limits:
                    cpu: "5"
                    memory: 6656Mi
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
                    cpu: 250m
                    memory: 4Gi
                  limits:
                    cpu: "1"
                    memory: 4Gi
  # The Deployment has no `replicas` (the HPA owns it): it starts at 1 and the HPA raises it
  # to minReplicas within its first sync (~15 s).
  - target:
      kind: HorizontalPodAutoscaler
      name: graspd
    patch: |-
      apiVersion: autoscaling/v2
      kind: HorizontalPodAutoscaler
      metadata:
        name: graspd
      spec:
        minReplicas: 3
        maxReplicas: 12
  - target:
      kind: PodDisruptionBudget
      name: graspd
    patch: |-
      apiVersion: policy/v1
      kind: PodDisruptionBudget
      metadata:
        name: graspd
      spec:
        maxUnavailable: null
        minAvailable: 2
