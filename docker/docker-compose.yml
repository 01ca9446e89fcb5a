# IOM deployment: iomd behind nginx (TLS). Run from this directory:
#
#   cp iomd.env.example iomd.env     # then put your token hashes in it
#   mkdir -p certs                   # tls.crt + tls.key (README.md)
#   docker compose up -d --build     # iomd + nginx on :443 (and :80)
#
# podman-compose 1.0.3 (Debian 12) ignores profiles: name the services,
#   podman-compose up -d iomd nginx
# Open-file limit: see docker-compose.ulimits.yml (an override: hosts that
# refuse to raise rlimits in containers start the stack without it).
#
# Profiles:
#   dev  the mock VLM (iom-mock-vlm). Point iomd at it with the override:
#          docker compose -f docker-compose.yml -f docker-compose.dev.yml \
#            --profile dev up -d
#   sim  one evaluation run of the simulator against iomd (needs a token in
#        IOM_SIM_TOKEN, see README.md):
#          IOM_SIM_TOKEN=... docker compose --profile sim run --rm sim
#   fleet  PostgreSQL, two iomd replicas on it (iomd-a, iomd-b), nginx-fleet
#        in front of both, and the mock VLM; instead of iomd + nginx (it
#        takes the same host ports), so name its services (a profile adds
#        to the services without one). Needs secrets/db-password (README.md):
#          docker compose --profile fleet up -d postgres mock-vlm iomd-a \
#            iomd-b nginx-fleet
#        podman-compose: the same services, then the alias step of
#        README.md ("podman")
#
# docker/README.md explains every part; tests/deploy checks this file.

name: iom

x-iom-image: &iom-image
  image: ${IOM_IMAGE:-iom:latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
    target: runtime

# One fleet replica (profile fleet): iomd on the shared PostgreSQL. The two
# replicas differ only in their name and their data volume, which holds the
# replica's saved recognizer index; the memory itself is in PostgreSQL.
x-iomd-replica: &iomd-replica
  <<: *iom-image
  profiles: [fleet]
  entrypoint: ["iomd"]
  env_file:
    # The same settings file as the single iomd (tokens, logging, limits).
    - iomd.env
  environment: &iomd-replica-env
    # The role and database docker/postgres-start creates. The password is
    # not here: iomd reads it from the secret (docs/operations.md).
    IOM_DATABASE_URL: postgresql://iom@postgres:5432/iom
    IOM_DATABASE_PASSWORD_FILE: /run/secrets/iom-db-password
    IOM_VLM_BASE_URL: http://mock-vlm:8000/v1
    IOM_VLM_MODEL: iom-mock-vlm
  secrets: [iom-db-password]
  expose: ["8080"]
  networks:
    default:
      # nginx-fleet.conf proxies to this alias: the engine's DNS answers it
      # with the address of every running replica.
      aliases: [iomd-fleet]
  healthcheck:
    test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/readyz"]
    interval: 10s
    timeout: 3s
    start_period: 30s
    retries: 3
  stop_signal: SIGTERM
  stop_grace_period: 30s
  depends_on:
    postgres:
      condition: service_healthy
    mock-vlm:
      condition: service_started
  restart: unless-stopped

services:
  iomd:
    <<: *iom-image
    # As in the image: iomd with IOM_LISTEN=0.0.0.0:8080 and
    # IOM_DATA_DIR=/var/lib/iom; options come from iomd.env. Extra
    # arguments go to iomd: docker compose run --rm iomd --hash-token T
    entrypoint: ["iomd"]
    env_file:
      # Tokens (IOM_TOKENS) and any other IOM_* setting. iomd refuses to
      # serve 0.0.0.0 without tokens; iomd.env.example sets placeholder
      # hashes that no token matches, so nothing is open until you replace
      # them. (IOM_ALLOW_UNAUTHENTICATED_REMOTE=true would serve without
      # tokens: only on a network you trust completely.)
      - iomd.env
    volumes:
      - iom-data:/var/lib/iom
    # Not published: clients go through nginx. For a host-local port,
    # uncomment (loopback only):
    # ports: ["127.0.0.1:8080:8080"]
    expose: ["8080"]
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/readyz"]
      interval: 10s
      timeout: 3s
      start_period: 30s
      retries: 3
    # More than iomd's --shutdown-drain-ms (10 s) so SIGTERM can drain and
    # checkpoint before docker sends SIGKILL.
    stop_signal: SIGTERM
    stop_grace_period: 30s
    # A crash (or SIGKILL) is restarted by the engine; nginx finds the new
    # address through the engine's DNS (nginx.conf, resolver).
    restart: unless-stopped

  nginx:
    image: ${IOM_NGINX_IMAGE:-iom-nginx:latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: nginx
    ports:
      - "${IOM_HTTPS_PORT:-443}:443"
      - "${IOM_HTTP_PORT:-80}:80"
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
      - ./certs:/etc/nginx/certs:ro
    # nginx looks iomd up per request (nginx.conf), so it follows iomd to
    # a new address after the engine restarts it; restart: true also
    # restarts nginx when compose itself restarts iomd.
    depends_on:
      iomd:
        condition: service_healthy
        restart: true
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1/readyz"]
      interval: 30s
      timeout: 3s
      retries: 3
    restart: unless-stopped

  mock-vlm:
    <<: *iom-image
    profiles: [dev, fleet]
    entrypoint: []
    command: ["iom-mock-vlm", "--listen", "0.0.0.0:8000", "--log-level", "info"]
    expose: ["8000"]
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8000/v1/models"]
      interval: 10s
      timeout: 3s
      retries: 3

  sim:
    <<: *iom-image
    profiles: [sim]
    entrypoint: []
    # The paper's evaluation, small: 10 instances per task, 5 encounters
    # each. The token needs admin scope (the run deletes the instances it
    # created); with a write token add --no-cleanup.
    command:
      - iom-sim
      - eval
      - --server
      - http://iomd:8080
      - --tasks
      - microwave:10,door:10,bottle:10,cabinet:10
      - --out
      - /out/report.json
      - --plot
      - /out/ops_by_encounter.png
    environment:
      IOM_TOKEN: ${IOM_SIM_TOKEN:-}
    # Writes the report into ./out: create it first (mkdir -p out) and run
    # as its owner, IOM_SIM_USER=$(id -u):$(id -g).
    user: "${IOM_SIM_USER:-10001:10001}"
    volumes:
      - ./out:/out
    depends_on:
      iomd:
        condition: service_healthy
    restart: "no"

  # --- profile fleet: PostgreSQL, two replicas, nginx in front ------------
  postgres:
    image: ${IOM_POSTGRES_IMAGE:-iom-postgres:latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: postgres
    profiles: [fleet]
    # docker/postgres-start: on the first start it creates the cluster in
    # the volume, the role iom and the database iom with the secret's
    # password; then PostgreSQL 15 in the foreground. Not published.
    environment:
      IOM_PG_PASSWORD_FILE: /run/secrets/iom-db-password
    secrets: [iom-db-password]
    volumes:
      - iom-pg-data:/var/lib/postgresql/data
    expose: ["5432"]
    healthcheck:
      test: ["CMD", "/usr/lib/postgresql/15/bin/pg_isready", "-h", "127.0.0.1",
             "-U", "iom", "-d", "iom"]
      interval: 10s
      timeout: 3s
      start_period: 30s
      retries: 3
    # SIGINT is PostgreSQL's fast shutdown: open transactions are rolled
    # back (iomd retries or answers 503), then a clean checkpoint.
    stop_signal: SIGINT
    stop_grace_period: 60s
    restart: unless-stopped

  iomd-a:
    <<: *iomd-replica
    environment:
      <<: *iomd-replica-env
      # The name it claims jobs under: stable across container re-creation,
      # so a restarted replica requeues its own unfinished jobs at once.
      IOM_REPLICA_ID: iomd-a
    volumes:
      - iom-fleet-a:/var/lib/iom

  iomd-b:
    <<: *iomd-replica
    environment:
      <<: *iomd-replica-env
      IOM_REPLICA_ID: iomd-b
    volumes:
      - iom-fleet-b:/var/lib/iom

  nginx-fleet:
    image: ${IOM_NGINX_IMAGE:-iom-nginx:latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: nginx
    profiles: [fleet]
    ports:
      - "${IOM_HTTPS_PORT:-443}:443"
      - "${IOM_HTTP_PORT:-80}:80"
    volumes:
      - ./nginx-fleet.conf:/etc/nginx/nginx.conf:ro
      - ./certs:/etc/nginx/certs:ro
    # nginx looks the alias iomd-fleet up per request (nginx-fleet.conf):
    # a replica that is down drops out of the engine's answer, a restarted
    # one comes back into it, with nginx left running.
    depends_on:
      iomd-a:
        condition: service_healthy
      iomd-b:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1/readyz"]
      interval: 30s
      timeout: 3s
      retries: 3
    restart: unless-stopped

volumes:
  iom-data:
  iom-pg-data:
  iom-fleet-a:
  iom-fleet-b:

secrets:
  # The PostgreSQL password of the role iom, one line (docker/README.md,
  # "Fleet"): read by postgres-start on the first start and by both
  # replicas. Not committed.
  iom-db-password:
    file: ./secrets/db-password
