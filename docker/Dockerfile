# IOM images, built from the repository root:
#   docker build -f docker/Dockerfile -t iom .                 # iomd (the last stage)
#   docker build -f docker/Dockerfile --target nginx -t iom-nginx .
# docker/docker-compose.yml builds both. Packages come from the same
# scripts/install-deps sets CI uses; tests/deploy checks that this file
# calls exactly those scripts and that the runtime set covers the binaries.

# --- build: compile and install into /opt/iom ------------------------------
FROM debian:12 AS build
WORKDIR /src
# The package layer is cached until the package list changes.
COPY scripts/install-deps scripts/install-deps
RUN scripts/install-deps build && rm -rf /var/lib/apt/lists/*
COPY . .
# CI builds with -Werror (scripts/build's default); an image build should not
# fail on a warning that a newer optimisation level brings up.
RUN BUILD_DIR=/build scripts/build -DIOM_BUILD_TESTS=OFF -DIOM_BUILD_BENCH=OFF \
      -DCMAKE_BUILD_TYPE=Release -DIOM_WERROR=OFF \
 && cmake --install /build --prefix /opt/iom --strip \
 && install -m 0755 -s /build/bin/iom-sim /build/bin/iom-mock-vlm /opt/iom/bin/ \
 && /opt/iom/bin/iomd --version

# --- nginx: the TLS front (docker/nginx.conf) ------------------------------
FROM debian:12 AS nginx
COPY scripts/install-deps /tmp/scripts/install-deps
RUN /tmp/scripts/install-deps proxy && rm -rf /var/lib/apt/lists/* /tmp/scripts \
 && rm -f /etc/nginx/sites-enabled/default
COPY docker/nginx.conf /etc/nginx/nginx.conf
EXPOSE 80 443
# SIGQUIT: finish the requests in flight, then exit.
STOPSIGNAL SIGQUIT
CMD ["nginx", "-g", "daemon off;"]

# --- runtime: iomd, iomctl, iom-sim, iom-mock-vlm on Debian 12 -------------
FROM debian:12 AS runtime
COPY scripts/install-deps /tmp/scripts/install-deps
RUN /tmp/scripts/install-deps runtime && rm -rf /var/lib/apt/lists/* /tmp/scripts
RUN groupadd --system --gid 10001 iom \
 && useradd --system --uid 10001 --gid iom --home-dir /var/lib/iom \
      --no-create-home --shell /usr/sbin/nologin iom \
 && install -d -o iom -g iom -m 0750 /var/lib/iom
COPY --from=build /opt/iom/bin/ /usr/local/bin/
# A named volume mounted here starts with this directory's owner (iom).
ENV IOM_LISTEN=0.0.0.0:8080 \
    IOM_DATA_DIR=/var/lib/iom
# iomd refuses a non-loopback address without tokens: set IOM_TOKENS or
# IOM_TOKENS_FILE (docker/iomd.env.example), or deliberately
# IOM_ALLOW_UNAUTHENTICATED_REMOTE=true.
VOLUME ["/var/lib/iom"]
EXPOSE 8080
USER iom
WORKDIR /var/lib/iom
# /readyz: 200 once the store is open and migrated, 503 while shutting down.
# The port follows IOM_LISTEN.
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 \
  CMD curl -fsS -o /dev/null "http://127.0.0.1:${IOM_LISTEN##*:}/readyz" || exit 1
# iomd drains in-flight requests on SIGTERM (--shutdown-drain-ms, 10 s by
# default): give `docker stop` more than that (compose: stop_grace_period).
STOPSIGNAL SIGTERM
ENTRYPOINT ["iomd"]

