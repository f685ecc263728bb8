#include "spherelet/server/static_files.h"

#include <gtest/gtest.h>

#include <fstream>

#include "server_fixture.h"
#include "spherelet/server/api_error.h"

namespace spherelet::server {
namespace {

namespace fs = std::filesystem;

struct Web {
  testing::TempDir dir;
  fs::path root = dir.path() / "web";
  Web() {
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "home";
    std::ofstream(root / "js" / "app.js") << "app";
    std::ofstream(root / "space name.css") << "css";
    std::ofstream(dir.path() / "secret") << "secret";
    // A sibling folder whose name starts like the root's: not inside it.
    fs::create_directories(dir.path() / "web-private");
    std::ofstream(dir.path() / "web-private" / "key") << "key";
    fs::create_symlink(dir.path() / "secret", root / "link");
    fs::create_symlink(root / "js" / "app.js", root / "inner-link.js");
  }
};

bool refused(const StaticFiles& files, const std::string& path) {
  try {
    files.resolve(path);
  } catch (const ApiError& e) {
    return e.status() == 400 && e.code() == "bad_path";
  }
  return false;
}

TEST(StaticFilesTest, ResolvesFilesAndIndexes) {
  Web web;
  const StaticFiles files(web.root);
  const auto home = files.resolve("/");
  ASSERT_TRUE(home);
  EXPECT_EQ(home->path.filename(), "index.html");
  EXPECT_EQ(home->size, 4u);
  EXPECT_EQ(home->content_type, "text/html; charset=utf-8");
  const auto app = files.resolve("/js/app.js");
  ASSERT_TRUE(app);
  EXPECT_EQ(app->content_type, "text/javascript; charset=utf-8");
  EXPECT_TRUE(files.resolve("/space%20name.css"));
  EXPECT_FALSE(files.resolve("/js"));  // a folder without index.html
  EXPECT_FALSE(files.resolve("/missing"));
}

TEST(StaticFilesTest, EtagChangesWithTheFile) {
  Web web;
  const StaticFiles files(web.root);
  const std::string before = files.resolve("/js/app.js")->etag;
  std::ofstream(web.root / "js" / "app.js") << "a longer app";
  EXPECT_NE(files.resolve("/js/app.js")->etag, before);
  EXPECT_EQ(before.front(), '"');
  EXPECT_EQ(before.back(), '"');
}

TEST(StaticFilesTest, RefusesTraversalInEveryEncoding) {
  Web web;
  const StaticFiles files(web.root);
  for (const char* path :
       {"/../secret", "/js/../../secret", "/%2e%2e/secret", "/%2E%2E/secret", "/.%2e/secret",
        "/js/..%2f..%2fsecret", "/js/%2e%2e%2f%2e%2e%2fsecret", "/./index.html", "/..",
        "/js\\..\\..\\secret", "/%5c..%5csecret", "/%00", "/%zz", "relative"}) {
    SCOPED_TRACE(path);
    EXPECT_TRUE(refused(files, path));
  }
}

TEST(StaticFilesTest, FollowsNoLinkOutOfTheRoot) {
  Web web;
  const StaticFiles files(web.root);
  EXPECT_FALSE(files.resolve("/link"));
  // A doubled slash does not make the rest an absolute path.
  EXPECT_FALSE(files.resolve("//etc/passwd"));
  EXPECT_FALSE(files.resolve("/%2Fetc%2Fpasswd"));
  EXPECT_TRUE(files.resolve("//js//app.js"));
  EXPECT_TRUE(files.resolve("/inner-link.js"));  // a link that stays inside is fine
  // Prefix-named sibling folders are outside, however they are reached.
  EXPECT_TRUE(refused(files, "/../web-private/key"));
}

TEST(StaticFilesTest, RootMustBeADirectory) {
  Web web;
  EXPECT_THROW(StaticFiles(web.root / "index.html"), std::runtime_error);
  EXPECT_THROW(StaticFiles(web.root / "nope"), std::runtime_error);
}

TEST(ContentTypeTest, ByExtensionCaseInsensitively) {
  EXPECT_EQ(content_type_for("a.HTML"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("m.wasm"), "application/wasm");
  EXPECT_EQ(content_type_for("x.json"), "application/json");
  EXPECT_EQ(content_type_for("x.svg"), "image/svg+xml");
  EXPECT_EQ(content_type_for("README"), "application/octet-stream");
  EXPECT_EQ(content_type_for("x.unknown"), "application/octet-stream");
}

}  // namespace
}  // namespace spherelet::server
