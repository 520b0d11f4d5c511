apiVersion: v1
kind: Namespace
metadata:
  name: graspd-dev
  labels:
    app.kubernetes.io/part-of: graspd
