# tests/docker/: the scale-out of docker/compose.yaml without containers. nginx_cache_test.sh runs
# Debian's nginx with docker/nginx/nginx.conf in front of two spherelet-serve processes on loopback
# (cache hits, identical ETags, no request lost when a replica is killed under wrk load).
add_test(NAME docker.NginxCacheInFrontOfTwoReplicas
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/nginx_cache_test.sh $<TARGET_FILE:spherelet>
                 $<TARGET_FILE:spherelet-serve>)
set_tests_properties(docker.NginxCacheInFrontOfTwoReplicas PROPERTIES TIMEOUT 120)
