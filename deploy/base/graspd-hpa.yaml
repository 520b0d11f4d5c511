# Scales on CPU against requests.cpu (= --workers cores): at 70 % a replica solves ~40 of its
# ~60 plans/s (bunny), leaving room for bursts while new pods start (seconds: no warm-up; their
# local caches start empty, so the first plan of each mesh loads its hierarchy from Redis,
# ~34 ms for the bunny, or builds it, 0.4 s). Needs metrics-server (or another resource-metrics
# API) in the cluster.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: graspd
  minReplicas: 2
  maxReplicas: 6
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Percent
          value: 100          # at most double every 30 s
          periodSeconds: 30
    scaleDown:
      # Slowly: every removed replica drains (up to 45 s) and takes its warm caches with it.
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
