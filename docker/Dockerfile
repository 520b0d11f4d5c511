# graspd container image: the gRPC server and graspctl, on Debian 12 (see docker/README.md).
#
#   podman build --format docker -f docker/Dockerfile -t localhost/graspd:dev .   # from the repo root
#   docker build -f docker/Dockerfile -t graspd:dev .
#
# Two stages on the same base: `build` installs the toolchain with scripts/bootstrap.sh (the one
# package list of the project) and builds only graspd and graspctl; the runtime stage gets the
# two stripped binaries plus exactly the Debian packages that own the shared libraries they link
# (found with ldd + dpkg -S in the build stage, pinned to the same versions), and nothing else.

# ---------------------------------------------------------------------------------------------
FROM debian:bookworm-slim AS build
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive
# Parallel compile jobs (the CGAL translation unit alone takes ~1 GB of RAM).
ARG JOBS=2

# The toolchain and -dev packages, in a layer of its own: it is rebuilt only when the package
# list changes, not when the sources do. npm (the Node client, buf) is not needed here.
COPY scripts/bootstrap.sh /src/scripts/bootstrap.sh
RUN GRASPD_BOOTSTRAP_NO_NPM=1 /src/scripts/bootstrap.sh >/tmp/bootstrap.log 2>&1 \
      || { tail -50 /tmp/bootstrap.log; exit 1; }; \
    tail -1 /tmp/bootstrap.log && rm -rf /var/lib/apt/lists/* /tmp/bootstrap.log

WORKDIR /src
COPY . .
RUN cmake --preset default -DGRASPD_BUILD_TESTS=OFF -DGRASPD_BUILD_BENCHMARKS=OFF >/dev/null \
 && cmake --build --preset default -j "${JOBS}" --target graspd graspctl \
 && install -d /out/bin \
 && install -m 0755 -s build/server/graspd build/client/graspctl /out/bin/

# The runtime packages: the owner of every shared library the binaries load, as pkg:arch=version.
RUN libs="$(ldd /out/bin/* | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u)" \
 && for lib in $libs; do \
      owner="$(dpkg -S "$lib" 2>/dev/null || dpkg -S "$(readlink -f "$lib")" 2>/dev/null)" \
        || { echo "no Debian package owns $lib" >&2; exit 1; }; \
      echo "${owner%%: *}"; \
    done | tr ', ' '\n\n' | sed '/^$/d' | sort -u \
    | xargs dpkg-query -W -f='${binary:Package}=${Version}\n' >/out/runtime-packages.txt \
 && cat /out/runtime-packages.txt

# ---------------------------------------------------------------------------------------------
FROM debian:bookworm-slim
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
COPY --from=build /out/runtime-packages.txt /usr/local/share/graspd/runtime-packages.txt
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      $(cat /usr/local/share/graspd/runtime-packages.txt) >/dev/null \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/* /var/log/apt/* /var/log/dpkg.log \
 && groupadd --system --gid 10001 graspd \
 && useradd --system --uid 10001 --gid graspd --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin graspd

COPY --from=build /out/bin/ /usr/local/bin/

# Not root: uid/gid 10001. graspd keeps its caches in memory and writes nothing to disk.
USER 10001:10001
EXPOSE 50051
# The listen address is part of the entrypoint; arguments given to `run` are appended as more
# flags (a later --address overrides this one, e.g. `run IMAGE --address 0.0.0.0:6000`).
# graspd blocks SIGTERM/SIGINT and takes them with sigwait, which works as PID 1: no init needed.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/graspd", "--address=0.0.0.0:50051"]
CMD []
# Healthy iff grpc.health.v1 says SERVING (NOT_SERVING while draining). Uses port 50051: give
# --health-cmd when the listen address is changed. (podman keeps it only with --format docker.)
HEALTHCHECK --interval=10s --timeout=5s --retries=3 \
  CMD ["/usr/local/bin/graspctl", "health", "--server", "127.0.0.1:50051", "--timeout", "2"]
