# spherelet scaled out: several replicas of the image behind nginx as a caching reverse proxy
# (issue 6; docker/README.md). From the repository's root:
#
#   docker compose -f docker/compose.yaml up --build        then open http://localhost:8080
#   docker compose -f docker/compose.yaml up --scale spherelet=5    (more replicas)
#
# nginx (docker/nginx/) keys its cache on the URL and keeps what the server's Cache-Control
# allows (patches for a year: they are immutable for a forest version), spreads the misses over
# the replicas round-robin, skips a replica that fails (passive health checks) and retries a
# failed request on the next one. tests/docker/ runs the same nginx configuration in front of two
# local replicas in CI.
name: spherelet

services:
  spherelet:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: spherelet:latest
    deploy:
      replicas: 3
    # Each replica holds the level-10 forest's tables: about 1.4 GB resident (docker/README.md).
    expose:
      - "8080"
    read_only: true
    restart: unless-stopped
    # SIGTERM drains: in-flight requests are answered within the server's 10 s grace.
    stop_grace_period: 15s

  cache:
    build: nginx
    image: spherelet-cache:latest
    ports:
      - "8080:8080"
    volumes:
      - cache:/var/cache/spherelet-nginx
    depends_on:
      spherelet:
        # nginx resolves `spherelet` to the replicas' addresses when it starts (replicas.conf),
        # so it starts once they answer /healthz. After `--scale`, restart it:
        # `docker compose -f docker/compose.yaml restart cache`.
        condition: service_healthy
    restart: unless-stopped

volumes:
  cache:
