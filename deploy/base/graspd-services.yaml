# Two Services over the same pods.
#
# graspd-headless (clusterIP: None): DNS returns one A record per ready pod, so a gRPC client
#   with `dns:///graspd-headless.<ns>.svc.cluster.local:50051` and the round_robin policy
#   opens a connection to every replica and spreads calls over them. Use this one.
# graspd (ClusterIP): one virtual IP; kube-proxy balances *connections*, and a gRPC channel is
#   one long-lived HTTP/2 connection, so each client sticks to one replica. Fine for simple or
#   short-lived clients (graspctl) and for a gRPC-aware proxy or mesh (Envoy, Linkerd) that
#   balances per request itself.
apiVersion: v1
kind: Service
metadata:
  name: graspd-headless
  labels:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
spec:
  clusterIP: None
  # Draining and not-yet-ready pods stay out of DNS.
  publishNotReadyAddresses: false
  selector:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c   # gRPC over cleartext HTTP/2 (for meshes, gateways)
---
apiVersion: v1
kind: Service
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: graspd
    app.kubernetes.io/component: planner
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
