# IOM images, built from the repository root:
#   docker build -f docker/Dockerfile -t iom .                 # iomd (the last stage)
#   docker build -f docker/Dockerfile --target nginx -t iom-nginx .
#   docker build -f docker/Dockerfile --target postgres -t iom-postgres .  # fleet
# docker/docker-compose.yml builds both. Packages come from the same
# scripts/install-deps sets CI uses; tests/deploy checks that this file
# calls exactly those scripts and that the runtime set covers the binaries.
# scripts/compose-test builds the `prebuilt` stage instead of `runtime`: the
# same image from binaries built outside (a context it assembles), to run
# the stack without compiling again.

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
 && rm -f /etc/nginx/sites-enabled/default \
 && echo "resolver 127.0.0.11 valid=5s ipv6=off;" > /etc/nginx/iom-resolver.conf
COPY docker/nginx.conf /etc/nginx/nginx.conf
# Writes the engine's DNS server into /etc/nginx/iom-resolver.conf (the
# default above is Docker's), then runs the command.
COPY docker/nginx-start /usr/local/bin/nginx-start
EXPOSE 80 443
# SIGQUIT: finish the requests in flight, then exit.
STOPSIGNAL SIGQUIT
ENTRYPOINT ["nginx-start"]
CMD ["nginx", "-g", "daemon off;"]

# --- postgres: the fleet profile's shared store (docker-compose.yml) --------
# Debian 12's PostgreSQL 15, the version iomd's PostgreSQL backend is tested
# against. The package's own cluster is dropped: docker/postgres-start
# creates one in the volume on first start, with the role and database iomd
# uses and the password of the compose secret.
FROM debian:12 AS postgres
COPY scripts/install-deps /tmp/scripts/install-deps
RUN /tmp/scripts/install-deps postgres && rm -rf /var/lib/apt/lists/* /tmp/scripts \
 && pg_dropcluster --stop 15 main \
 && install -d -o postgres -g postgres -m 0700 /var/lib/postgresql/data
COPY docker/postgres-start /usr/local/bin/postgres-start
ENV PGDATA=/var/lib/postgresql/data
VOLUME ["/var/lib/postgresql/data"]
EXPOSE 5432
# SIGINT: PostgreSQL's fast shutdown (rolls back open transactions, then a
# clean checkpoint); SIGTERM would wait for every client to leave.
STOPSIGNAL SIGINT
ENTRYPOINT ["postgres-start"]

# --- runtime-deps: the runtime packages, from which the image takes files --
FROM debian:12 AS runtime-deps
COPY scripts/install-deps /tmp/scripts/install-deps
RUN /tmp/scripts/install-deps runtime && rm -rf /var/lib/apt/lists/* /tmp/scripts
RUN groupadd --system --gid 10001 iom \
 && useradd --system --uid 10001 --gid iom --home-dir /var/lib/iom \
      --no-create-home --shell /usr/sbin/nologin iom
COPY docker/iom-rootfs /usr/local/sbin/iom-rootfs

# The packages bring far more than the binaries load (Mesa and LLVM behind
# libGLX, GDAL's data, Tesseract...): the image gets only the ldd closure of
# the binaries, assembled here by docker/iom-rootfs.
FROM runtime-deps AS runtime-root
COPY --from=build /opt/iom/bin/ /opt/iom/bin/
RUN iom-rootfs /opt/iom/bin /rootfs

# scripts/compose-test's variant: the binaries of a build outside (its
# context holds scripts/install-deps, docker/ and bin/, not the repository).
FROM runtime-deps AS prebuilt-root
COPY bin/ /opt/iom/bin/
RUN iom-rootfs /opt/iom/bin /rootfs && chroot /rootfs iomd --version

# --- prebuilt: the runtime image from binaries built outside -------------
# Identical to `runtime` below but for the stage it copies from
# (tests/deploy checks that the two agree).
FROM scratch AS prebuilt
COPY --from=prebuilt-root /rootfs/ /
# A named volume mounted here starts with this directory's owner (iom).
ENV IOM_LISTEN=0.0.0.0:8080 \
    IOM_DATA_DIR=/var/lib/iom \
    PATH=/usr/local/bin:/usr/bin:/bin
VOLUME ["/var/lib/iom"]
EXPOSE 8080
USER iom
WORKDIR /var/lib/iom
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 \
  CMD curl -fsS -o /dev/null "http://127.0.0.1:${IOM_LISTEN##*:}/readyz" || exit 1
STOPSIGNAL SIGTERM
ENTRYPOINT ["iomd"]

# --- runtime: iomd, iomctl, iom-sim, iom-mock-vlm (the default target) -----
FROM scratch AS runtime
COPY --from=runtime-root /rootfs/ /
# A named volume mounted here starts with this directory's owner (iom).
ENV IOM_LISTEN=0.0.0.0:8080 \
    IOM_DATA_DIR=/var/lib/iom \
    PATH=/usr/local/bin:/usr/bin:/bin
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
