# Voluntary disruptions (node drains, cluster upgrades) take at most one replica at a time;
# each one drains its in-flight calls first (see graspd-deployment.yaml).
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: graspd
      app.kubernetes.io/component: planner
