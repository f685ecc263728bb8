// /v1/openapi.json against the router (routes.h), on the real server on loopback: every route the
// router answers is described, every described operation is a route, and each answers 200 when
// asked with the description's own examples. (web-client/tests/api/openapi.test.mjs validates
// the served document with @apidevtools/swagger-parser.)

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "server_fixture.h"
#include "spherelet/server/routes.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

const json& document() {
  static const json d = [] {
    Client c(deep_server().port());
    const Reply r = c.get("/v1/openapi.json");
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.header("content-type"), "application/json");
    return json::parse(r.body);
  }();
  return d;
}

// A parameter, following a $ref into components.
const json& resolve(const json& p) {
  if (!p.contains("$ref")) return p;
  const std::string ref = p["$ref"];  // "#/components/parameters/Name"
  return document()["components"]["parameters"][ref.substr(ref.rfind('/') + 1)];
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

constexpr std::string_view kUnderForest = "/v1/forests/{forest}/";

// The file in the source tree, and each operation of a bare route from a forest described again
// under /v1/forests/{forest}/: the same but for its id and the Forest parameter first.
TEST(ServerOpenApi, IsTheFileInTheSourceTreeWithEachForestRouteAlsoUnderAForest) {
  std::ifstream in(std::string(SPHERELET_SOURCE_DIR) + "/server/openapi/openapi.json");
  std::stringstream file;
  file << in.rdbuf();
  json served = document();
  int under_forest = 0;
  for (const auto& [path, ops] : document()["paths"].items()) {
    if (!path.starts_with(kUnderForest)) continue;
    const std::string bare = "/v1/" + path.substr(kUnderForest.size());
    ASSERT_TRUE(document()["paths"].contains(bare)) << path;
    for (const auto& [method, op] : ops.items()) {
      json expected = document()["paths"][bare][method];
      expected["operationId"] = expected["operationId"].get<std::string>() + "_forest";
      json parameters = json::array({{{"$ref", "#/components/parameters/Forest"}}});
      for (const json& p : expected.value("parameters", json::array())) parameters.push_back(p);
      expected["parameters"] = parameters;
      EXPECT_EQ(op, expected) << method << " " << path;
      ++under_forest;
    }
    served["paths"].erase(path);
  }
  EXPECT_EQ(served, json::parse(file.str()));
  EXPECT_EQ(document()["openapi"], "3.1.0");
  // info, patch, region, elevation (GET and POST), profile, grid, two of tiles, two of meshes.
  EXPECT_EQ(under_forest, 11);
}

TEST(ServerOpenApi, EveryRouteIsDescribedAndEveryDescriptionIsARoute) {
  std::set<std::string> router, described;
  for (const RouteSpec& r : routes()) router.insert(lower(r.method) + " " + std::string(r.path));
  for (const auto& [path, ops] : document()["paths"].items()) {
    for (const auto& [method, op] : ops.items()) described.insert(method + " " + path);
  }
  EXPECT_EQ(router, described);
}

// Each operation asked with its examples: path parameters substituted, required query parameters
// given, a POST with its body's example.
TEST(ServerOpenApi, EveryDescribedOperationAnswersItsExample) {
  Client c(deep_server().port());
  int asked = 0;
  for (const auto& [path, ops] : document()["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      std::string target = path, query;
      for (const json& raw : op.value("parameters", json::array())) {
        const json& p = resolve(raw);
        const std::string name = p["name"];
        if (p["in"] == "path") {
          ASSERT_TRUE(p.contains("example")) << path << " " << name;
          const std::string value =
              p["example"].is_string() ? p["example"].get<std::string>() : p["example"].dump();
          target.replace(target.find("{" + name + "}"), name.size() + 2, value);
        } else if (p.value("required", false)) {
          ASSERT_TRUE(p.contains("example")) << path << " " << name;
          const std::string value =
              p["example"].is_string() ? p["example"].get<std::string>() : p["example"].dump();
          query += (query.empty() ? "?" : "&") + name + "=" + value;
        }
      }
      Reply r;
      if (method == "post") {
        r = c.post(target + query,
                   op["requestBody"]["content"]["application/json"]["example"].dump());
      } else {
        r = c.get(target + query);
      }
      EXPECT_EQ(r.status, 200) << method << " " << target << query << ": " << r.body;
      ++asked;
    }
  }
  EXPECT_EQ(asked, static_cast<int>(routes().size()));
}

}  // namespace
}  // namespace spherelet::server::testing
