# The cache in front of the replicas of docker/compose.yaml: Debian's own nginx (the package the
# no-container test, tests/docker/, runs) with this folder's configuration.
FROM debian:bookworm-slim
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends nginx-light \
 && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /var/cache/spherelet-nginx
COPY nginx.conf replicas.conf listen.conf /etc/spherelet-nginx/
EXPOSE 8080
# /healthz through the cache: a replica answers it (never cached: no-store).
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && read -r line <&3 && [[ $line == *' 200 '* ]]"]
# SIGQUIT: nginx finishes the requests in flight, then exits.
STOPSIGNAL SIGQUIT
CMD ["nginx", "-e", "stderr", "-p", "/var/cache/spherelet-nginx/", "-c", "/etc/spherelet-nginx/nginx.conf", "-g", "daemon off;"]
