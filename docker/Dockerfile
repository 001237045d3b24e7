# Tessera's images, built from the repository's root:
#
#   podman --runtime runc build --format docker --network host --pull=never -f docker/Dockerfile -t tessera .
#   (or docker build -f docker/Dockerfile -t tessera .)
#
# Stages: `builder` builds and tests everything; `balancer` is nginx with docker/nginx.conf
# (compose.yaml's front); the last, the default, is the runtime: the server, the `tessera`
# client, the example scenes and the charts on a Debian base with only their shared
# libraries, run as an unprivileged user. The base is debian:12, which docker/prepare-podman.sh
# makes locally where no registry can be reached.
ARG BASE=docker.io/library/debian:12

FROM ${BASE} AS builder
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        g++ cmake ninja-build pkg-config python3 \
        nlohmann-json3-dev libboost-dev libstb-dev zlib1g-dev libgtest-dev libcpp-httplib-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# Every test that needs nothing from outside the image: not the browser test (chromium), the
# nginx test, nor the one that reads docker/ with PyYAML; the README's test command runs
# those on the host. The benchmarks are not built here (the image does not ship them). The
# release build is made with the renderer's profile, as on the host (scripts/build-release.sh).
RUN scripts/build-release.sh -DTESSERA_BUILD_BENCH=OFF \
 && ctest --preset release -j"$(nproc)" -E '^(e2e_browser|distributed_nginx|docker_files)$' \
 && cmake --install build/release --prefix /opt/tessera --strip

FROM ${BASE} AS balancer
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends nginx-light \
 && rm -rf /var/lib/apt/lists/* \
 && ln -sf /dev/stdout /var/log/nginx/access.log && ln -sf /dev/stderr /var/log/nginx/error.log
COPY docker/nginx.conf /etc/nginx/nginx.conf
EXPOSE 8080
STOPSIGNAL SIGQUIT
CMD ["nginx", "-g", "daemon off;"]

FROM ${BASE} AS runtime
# The server's and client's shared libraries (cpp-httplib brings OpenSSL, brotli and zlib,
# which the PNG encoder uses too).
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        libcpp-httplib0.11 zlib1g \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --no-create-home --home-dir /nonexistent \
        --shell /usr/sbin/nologin tessera
COPY --from=builder /opt/tessera/ /usr/local/
USER 10001:10001
WORKDIR /tmp
# Listen on every interface of the container (the server's own default is loopback only).
ENV TESSERA_HOST=0.0.0.0 TESSERA_PORT=8080
EXPOSE 8080
# SIGTERM drains: renders in flight finish (within --drain-timeout-s), then exit 0.
STOPSIGNAL SIGTERM
# Ready when /readyz says 200 (not while draining). bash's /dev/tcp: the image has no curl.
# (podman keeps a HEALTHCHECK only in the docker image format: build --format docker.)
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/${TESSERA_PORT} && printf 'GET /readyz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
ENTRYPOINT ["/usr/local/bin/tessera-server"]
