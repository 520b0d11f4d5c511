# Redis 7 for docker/compose.yaml, on the same Debian 12 base as graspd (Debian's redis-server
# 7.0), for machines that cannot pull docker.io/library/redis:7. Anywhere the official image can
# be pulled, `image: redis:7` in compose.yaml does the same job.
#
#   podman build -f docker/redis.Dockerfile -t localhost/graspd-redis:dev docker/
#
# A cache only: no persistence (graspd can rebuild everything it stores), LRU eviction at
# --maxmemory, protected mode off because only the compose network reaches it (never publish it).
FROM debian:bookworm-slim
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends redis-server \
      >/dev/null \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/* /var/log/apt/* /var/log/dpkg.log
# Debian's package makes the system user `redis`; run as it, in /var/lib/redis (its home).
USER redis
WORKDIR /var/lib/redis
EXPOSE 6379
ENTRYPOINT ["redis-server", "--bind", "0.0.0.0", "--port", "6379", "--protected-mode", "no", \
            "--save", "", "--appendonly", "no"]
CMD ["--maxmemory", "256mb", "--maxmemory-policy", "allkeys-lru"]
HEALTHCHECK --interval=5s --timeout=3s --retries=5 CMD ["redis-cli", "-p", "6379", "ping"]
