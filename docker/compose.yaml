# graspd + the Redis its replicas share (see docker/README.md).
#
#   podman-compose -f docker/compose.yaml up -d        # or: docker compose -f docker/compose.yaml up -d
#   build/client/graspctl health --server 127.0.0.1:50051
#   podman-compose -f docker/compose.yaml down
#
# Redis is built from docker/redis.Dockerfile (Debian's redis-server 7.0) because no registry is
# reachable here; where one is, `image: docker.io/library/redis:7` (and no `build:`) is the same.
# With podman's CNI backend, service names resolve only with the dnsname plugin
# (apt-get install golang-github-containernetworking-plugin-dnsname); netavark needs aardvark-dns.
name: graspd
services:
  redis:
    image: localhost/graspd-redis:dev
    build:
      context: ..
      dockerfile: docker/redis.Dockerfile
    # A cache only (no persistence, LRU at maxmemory); reached by graspd only, never published.
    command: ["--maxmemory", "256mb", "--maxmemory-policy", "allkeys-lru"]
    restart: unless-stopped

  graspd:
    image: localhost/graspd:dev
    build:
      context: ..
      dockerfile: docker/Dockerfile
    # Appended to the image's entrypoint `graspd --address=0.0.0.0:50051`.
    command: ["--redis", "redis:6379", "--workers", "2", "--grace_seconds", "8"]
    depends_on:
      - redis
    # GRASPD_PORT picks another host port (scripts/compose-test.sh uses a free one).
    ports:
      - "127.0.0.1:${GRASPD_PORT:-50051}:50051"
    # graspd drains for up to --grace_seconds on SIGTERM; the stop timeout must exceed it (podman
    # stop and podman-compose use 10 s; docker compose honours this).
    stop_grace_period: 15s
    restart: unless-stopped
