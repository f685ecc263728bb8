#include "spherelet/server/routes.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace spherelet::server {
namespace {

TEST(Routes, TemplatesMatchWholeSegmentsAndCaptureTheirParameters) {
  const auto m = match_route("GET", "/v1/tiles/terrarium/3/5/2.png");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->spec->route, Route::kTile);
  EXPECT_EQ(m->param("encoding"), "terrarium");
  EXPECT_EQ(m->param("z"), "3");
  EXPECT_EQ(m->param("x"), "5");
  EXPECT_EQ(m->param("y"), "2");
  EXPECT_EQ(m->param("nothing"), "");
  const auto j = match_route("HEAD", "/v1/tiles/mapbox.json");
  ASSERT_TRUE(j);
  EXPECT_EQ(j->spec->route, Route::kTileJson);
  EXPECT_EQ(j->param("encoding"), "mapbox");
  EXPECT_EQ(match_route("GET", "/v1/patch/07-0123")->param("name"), "07-0123");
  EXPECT_EQ(match_route("GET", "/")->spec->route, Route::kRoot);
}

TEST(Routes, OtherShapesAreNoRoute) {
  for (const char* path : {"/v1/tiles/terrarium/1/0.png", "/v1/tiles/terrarium/1/0/0/0.png",
                           "/v1/tiles/terrarium/1/0/0.jpg", "/v1/tiles/terrarium/1/0/.png",
                           "/v1/tiles/.json", "/v1/patch/", "/v1/patch/07/1", "/v1/info/",
                           "/v1/infox", "//v1/info", "v1/info", "", "/v1", "/index.html"}) {
    EXPECT_FALSE(match_route("GET", path)) << path;
  }
  EXPECT_FALSE(match_route("POST", "/v1/info"));
  EXPECT_FALSE(match_route("DELETE", "/v1/elevation"));
}

TEST(Routes, MethodsOfAPathAreEveryRoutesOnIt) {
  EXPECT_EQ(methods_of("/v1/elevation"), (std::vector<std::string_view>{"GET", "POST"}));
  EXPECT_EQ(methods_of("/v1/info"), (std::vector<std::string_view>{"GET"}));
  EXPECT_TRUE(methods_of("/v1/nothing").empty());
}

TEST(Routes, EachTemplateIsListedOncePerMethod) {
  std::set<std::string> seen;
  for (const RouteSpec& r : routes()) {
    EXPECT_TRUE(seen.insert(std::string(r.method) + " " + std::string(r.path)).second) << r.path;
    EXPECT_TRUE(r.path.starts_with('/')) << r.path;
  }
}

}  // namespace
}  // namespace spherelet::server
