apiVersion: v1
kind: Namespace
metadata:
  name: graspd
  labels:
    app.kubernetes.io/part-of: graspd
