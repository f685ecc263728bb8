# spherelet::server: the Boost.Beast HTTP server (../shared/DESIGN.md, "HTTP API"); depends on
# spherelet::core, spherelet::proto and nlohmann/json only.
