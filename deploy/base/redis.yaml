# The shared cache behind `graspd --redis graspd-redis:6379`: uploaded meshes and built
# hierarchies (serialised: 2.1 MB for the bunny, 34 ms to load vs 0.4 s to build) are found by
# every replica. A cache, not a store: no persistence (--save "", no AOF), LRU eviction at
# --maxmemory, entries expire after --redis_ttl_seconds, one replica. If it restarts empty or
# is down, graspd serves from local work and clients re-upload on NOT_FOUND, as after an
# eviction. Recreate: never two instances during a rollout.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspd-redis
  labels:
    app.kubernetes.io/name: redis
    app.kubernetes.io/component: cache
spec:
  replicas: 1
  revisionHistoryLimit: 5
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: redis
      app.kubernetes.io/component: cache
  template:
    metadata:
      labels:
        app.kubernetes.io/name: redis
        app.kubernetes.io/component: cache
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      terminationGracePeriodSeconds: 10
      securityContext:
        # uid/gid of the redis user in the official redis:*-alpine images; running as it
        # directly makes the entrypoint skip its chown/su-exec step.
        runAsNonRoot: true
        runAsUser: 999
        runAsGroup: 1000
        fsGroup: 1000
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: redis
          image: docker.io/library/redis:7.2-alpine
          imagePullPolicy: IfNotPresent
          args:
            - --port
            - "6379"
            - --maxmemory
            - $(REDIS_MAXMEMORY)
            - --maxmemory-policy
            - allkeys-lru
            - --save
            - ""
            - --appendonly
            - "no"
            - --protected-mode
            - "no"            # no password: reachable only through the NetworkPolicy below
          envFrom:
            - configMapRef:
                name: graspd-redis-config
          ports:
            - name: redis
              containerPort: 6379
              protocol: TCP
          readinessProbe:
            exec:
              command: ["redis-cli", "-p", "6379", "ping"]
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 3
          livenessProbe:
            tcpSocket:
              port: redis
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          # maxmemory caps the dataset only; the limit leaves ~25 % for client buffers,
          # fragmentation and the process itself.
          resources:
            requests:
              cpu: 100m
              memory: 1Gi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /data     # the image's working directory; nothing is persisted
      volumes:
        - name: data
          emptyDir:
            sizeLimit: 64Mi
---
apiVersion: v1
kind: Service
metadata:
  name: graspd-redis
  labels:
    app.kubernetes.io/name: redis
    app.kubernetes.io/component: cache
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: redis
    app.kubernetes.io/component: cache
  ports:
    - name: redis
      port: 6379
      targetPort: redis
      protocol: TCP
---
# Redis has no password: only graspd pods may connect (enforced where the CNI supports
# NetworkPolicy; elsewhere this object is inert).
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: graspd-redis
  labels:
    app.kubernetes.io/name: redis
    app.kubernetes.io/component: cache
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: redis
      app.kubernetes.io/component: cache
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: graspd
              app.kubernetes.io/component: planner
      ports:
        - protocol: TCP
          port: 6379
