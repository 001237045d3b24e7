# Three tessera-server replicas behind nginx (docker/nginx.conf), on http://localhost:8080:
# published on this machine's loopback only (127.0.0.1). Every replica takes the bearer
# tokens of the secret `tessera_tokens` (docker/tokens.txt unless TESSERA_TOKENS names another
# file; one token a line, docs/http-api.md "Tokens"). Make it once, then start:
#
#   openssl rand -hex 32 > docker/tokens.txt                (docker/.gitignore keeps it out)
#   docker compose -f docker/compose.yaml up --build        (from the repository's root)
#   podman-compose -f docker/compose.yaml up --build
#
# Renders with a body go to the replica with the fewest in flight, a kept scene's uploads and
# tiles to the replica its id hashes to; either is retried on another when one fails, and the
# client, which sees one server, uploads the scene again where it is missing:
#   tessera render SCENE --server http://localhost:8080 --token "$(head -n1 docker/tokens.txt)"
# To serve other machines, publish "8080:8080" instead: the tokens are then what keeps others
# out. After changing the file: `docker compose -f docker/compose.yaml kill -s HUP` re-reads it.
name: tessera

x-server: &server
  build:
    context: ..
    dockerfile: docker/Dockerfile
    target: runtime
  image: localhost/tessera:latest
  restart: unless-stopped
  environment:
    # One render at a time per replica, on every core the container gets: a tile's latency is
    # what the client waits on, and the balancer spreads the tiles.
    TESSERA_MAX_CONCURRENT: "1"
    TESSERA_DRAIN_TIMEOUT_S: "30"
    # Built scenes kept for their next tiles (docs/http-api.md, "Scenes").
    TESSERA_SCENE_CACHE_MB: "1024"
    TESSERA_TOKEN_FILE: /run/secrets/tessera_tokens
  secrets: [tessera_tokens]
  # Longer than the drain: SIGTERM lets the renders in flight finish.
  stop_grace_period: 40s
  healthcheck:
    test: ["CMD", "bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /readyz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
    interval: 10s
    timeout: 3s
    start_period: 5s
    retries: 3
  read_only: true
  tmpfs: [/tmp]
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]

services:
  server-1: *server
  server-2: *server
  server-3: *server
  nginx:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: balancer
    image: localhost/tessera-balancer:latest
    restart: unless-stopped
    ports: ["127.0.0.1:8080:8080"]
    depends_on:
      server-1: {condition: service_healthy}
      server-2: {condition: service_healthy}
      server-3: {condition: service_healthy}

secrets:
  tessera_tokens:
    file: ${TESSERA_TOKENS:-./tokens.txt}
