// The error promise of docs/design.md ("The error bound"), checked end to end through HTTP:
// what /v1/region streams, synthesised by a client with core's own code, differs from the
// forest's full-resolution representation by at most max_error at every finest vertex inside the
// box; and the progressive rule: with have=E0, only what a holder of E0's stream lacks is sent.
// (A second test file for server.h: this one is about the region stream's content.)

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <span>

#include "server_fixture.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/server/gzip.h"
#include "spherelet/server/server.h"
#include "spherelet/server/wire.h"
#include "spherelet/v1/patch.pb.h"

namespace spherelet::server::testing {
namespace {

struct Box {
  const char* name;
  LatLonBox box;
};
const Box kBoxes[] = {
    {"antimeridian", {170, -30, -165, 10}},
    {"north polar", {-180, 65, 180, 90}},
    {"small", {5.5, 44.2, 8.5, 46.9}},  // the western Alps, a few one-degree samples wide
    {"globe", {-180, -90, 180, 90}},
};
// 20 km and 5 km: where the coarse patch levels' stop bounds (the signed ones, error_bound.h)
// decide.
const double kBounds[] = {20000, 5000, 1000, 100, 10, 1};

std::string query(const LatLonBox& b, double e, std::optional<double> have = std::nullopt) {
  char text[200];
  std::snprintf(text, sizeof text, "/v1/region?bbox=%.17g,%.17g,%.17g,%.17g&max_error=%.17g",
                b.west, b.south, b.east, b.north, e);
  std::string q = text;
  if (have) q += "&have=" + std::to_string(*have);
  return q;
}

// The server and what a client needs besides the patches (/v1/info's root lambdas).
struct World {
  RunningServer server;
  std::vector<double> root_lambda;
  GeodesicForest forest{ShapeKind::kIcosahedron, kLevel};
  // The client synthesises with the rule the forest records (/v1/info's lifting_integrals).
  std::unique_ptr<WaveletTransform> transform =
      make_transform(forest, Basis::kLiftedButterfly, test_service()->header().lifting);
  std::unique_ptr<PatchLayout> layout;
  FlatVector<double> full;  // the full-resolution representation at every finest vertex

  World() {
    const auto info = nlohmann::json::parse(Client(server.port()).get("/v1/info").body);
    root_lambda = info["root_lambda"].get<std::vector<double>>();
    layout = std::make_unique<PatchLayout>(forest, info["band"].get<int>());
    std::string error;
    if (!load_coefficients(test_service()->store(), forest, full, &error)) {
      throw std::runtime_error(error);
    }
    transform->synthesise(full, 0, kLevel);
  }
};

World& world() {
  static World w;
  return w;
}

// A bytes field of a message as the core's decoders take it.
std::span<const uint8_t> bytes_of(const std::string& field) {
  return {reinterpret_cast<const uint8_t*>(field.data()), field.size()};
}

// The stream's Patch messages, in order; fails the test on a malformed stream.
std::vector<spherelet::v1::Patch> parse_stream(std::string_view body) {
  std::vector<spherelet::v1::Patch> patches;
  spherelet::v1::Patch p;
  while (read_delimited(body, p)) patches.push_back(p);
  EXPECT_TRUE(body.empty()) << body.size() << " bytes left over";
  return patches;
}

std::vector<spherelet::v1::Patch> fetch(Client& c, const std::string& target) {
  const Reply r = c.get(target);
  EXPECT_EQ(r.status, 200) << target << ": " << r.body;
  auto patches = parse_stream(r.body);
  EXPECT_EQ(r.header("x-spherelet-patch-count"), std::to_string(patches.size()));
  return patches;
}

// A client's dense array: the root lambdas and the dequantized gammas it was sent, zero
// elsewhere (the slot of each value found from the triangle name alone, patch_layout.h).
void apply(const World& w, const std::vector<spherelet::v1::Patch>& patches,
           FlatVector<double>& c) {
  for (const auto& p : patches) {
    const TriangleId id = TriangleId::from_raw(p.id());
    ASSERT_TRUE(id.valid());
    const std::vector<uint32_t> vertices = w.layout->patch_vertices(id);
    std::vector<int64_t> q;
    std::string error;
    ASSERT_TRUE(decode_coefficients(bytes_of(p.coefficients()), p.coefficient_count(), q, &error))
        << error;
    ASSERT_EQ(q.size(), vertices.size()) << TriangleId::from_raw(p.id()).to_string();
    for (size_t i = 0; i < q.size(); ++i) c[vertices[i]] = static_cast<double>(q[i]) * p.quantum();
  }
}

double max_error_in_box(const World& w, const std::vector<spherelet::v1::Patch>& patches,
                        const LatLonBox& box, size_t* vertices_inside) {
  FlatVector<double> c(w.forest.vertex_count(kLevel), 0.0);
  std::copy(w.root_lambda.begin(), w.root_lambda.end(), c.begin());
  apply(w, patches, c);
  w.transform->synthesise(c, 0, kLevel);
  double worst = 0;
  *vertices_inside = 0;
  const auto positions = w.forest.positions();
  for (size_t v = 0; v < c.size(); ++v) {
    if (!box.contains(to_lat_lon(positions[v]))) continue;
    ++*vertices_inside;
    worst = std::max(worst, std::abs(c[v] - w.full[v]));
  }
  return worst;
}

TEST(ServerRegionTest, StreamedPatchesMeetTheBoundAtEveryVertexInTheBox) {
  World& w = world();
  Client c(w.server.port());
  for (const Box& b : kBoxes) {
    size_t previous = 0;
    for (double e : kBounds) {
      SCOPED_TRACE(std::string(b.name) + " E=" + std::to_string(e));
      const auto patches = fetch(c, query(b.box, e));
      size_t inside = 0;
      EXPECT_LE(max_error_in_box(w, patches, b.box, &inside), e);
      EXPECT_GT(inside, 3u);
      // A smaller bound never needs fewer patches.
      EXPECT_GE(patches.size(), previous);
      previous = patches.size();
    }
  }
}

// Through HTTP at E = 0 (and a tiny E): the lifted forest's stream synthesises to the full
// resolution inside the box, to rounding. With the closure at 5 rings it was centimetres off.
TEST(ServerRegionTest, TheZeroErrorStreamIsTheFullResolutionInTheBox) {
  World& w = world();
  Client c(w.server.port());
  double scale = 0;
  for (double v : w.full) scale = std::max(scale, std::abs(v));
  for (const Box& b : kBoxes) {
    for (double e : {0.0, 1e-9}) {
      SCOPED_TRACE(std::string(b.name) + " E=" + std::to_string(e));
      size_t inside = 0;
      EXPECT_LE(max_error_in_box(w, fetch(c, query(b.box, e)), b.box, &inside), 1e-9 * scale);
      EXPECT_GT(inside, 3u);
    }
  }
}

TEST(ServerRegionTest, TheCheckCatchesAStreamThatLacksItsFinestPatches) {
  // The check above could fail: without the finest band the globe is off by far more than 1 m.
  World& w = world();
  Client c(w.server.port());
  auto patches = fetch(c, query(kBoxes[3].box, 1));
  const int finest = test_service()->patch_levels().back();
  std::erase_if(patches, [&](const spherelet::v1::Patch& p) {
    return TriangleId::from_raw(p.id()).level() == finest;
  });
  size_t inside = 0;
  EXPECT_GT(max_error_in_box(w, patches, kBoxes[3].box, &inside), 10);
}

TEST(ServerRegionTest, StreamIsCoarseToFineWithoutDuplicates) {
  Client c(world().server.port());
  const auto patches = fetch(c, query(kBoxes[3].box, 1));
  ASSERT_GT(patches.size(), 100u);
  std::set<uint64_t> seen;
  for (size_t i = 0; i < patches.size(); ++i) {
    EXPECT_TRUE(seen.insert(patches[i].id()).second)
        << TriangleId::from_raw(patches[i].id()).to_string();
    if (i == 0) continue;
    const auto a = TriangleId::from_raw(patches[i - 1].id());
    const auto b = TriangleId::from_raw(patches[i].id());
    EXPECT_TRUE(a.level() < b.level() || (a.level() == b.level() && a < b))
        << TriangleId::from_raw(patches[i - 1].id()).to_string() << " before "
        << TriangleId::from_raw(patches[i].id()).to_string();
  }
}

TEST(ServerRegionTest, ALargeStreamArrivesInManyChunks) {
  Client c(world().server.port());
  const Reply r = c.get(query(kBoxes[3].box, 0));
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("transfer-encoding"), "chunked");
  EXPECT_EQ(r.header("content-type"),
            "application/x-protobuf; messageType=\"spherelet.v1.Patch\"; delimited=true");
  // The whole forest at E = 0 is many times the chunk size: it cannot have been cut in one go.
  EXPECT_GT(r.body.size(), 4 * ServerOptions{}.region_chunk_bytes);
  EXPECT_GT(r.chunks, r.body.size() / ServerOptions{}.region_chunk_bytes);
}

TEST(ServerRegionTest, HaveSendsOnlyWhatTheHolderOfTheCoarserStreamLacks) {
  World& w = world();
  Client c(w.server.port());
  const std::pair<double, double> steps[] = {{1000, 100}, {100, 10}, {10, 1}};
  for (const Box& b : kBoxes) {
    for (const auto& [coarse, fine] : steps) {
      SCOPED_TRACE(std::string(b.name) + " " + std::to_string(coarse) + " -> " +
                   std::to_string(fine));
      const auto held = fetch(c, query(b.box, coarse));
      const auto all = fetch(c, query(b.box, fine));
      const auto diff = fetch(c, query(b.box, fine, coarse));
      // Every patch streamed for the larger bound is streamed, byte for byte, for the smaller.
      std::map<uint64_t, std::string> fine_bytes;
      for (const auto& p : all) fine_bytes[p.id()] = p.SerializeAsString();
      std::set<uint64_t> held_ids;
      for (const auto& p : held) {
        held_ids.insert(p.id());
        ASSERT_TRUE(fine_bytes.count(p.id())) << TriangleId::from_raw(p.id()).to_string();
        EXPECT_EQ(fine_bytes[p.id()], p.SerializeAsString())
            << TriangleId::from_raw(p.id()).to_string();
      }
      // The difference re-sends nothing held, and held + difference meets the smaller bound.
      for (const auto& p : diff)
        EXPECT_FALSE(held_ids.count(p.id())) << TriangleId::from_raw(p.id()).to_string();
      EXPECT_EQ(held.size() + diff.size(), all.size());
      std::vector<spherelet::v1::Patch> both = held;
      both.insert(both.end(), diff.begin(), diff.end());
      size_t inside = 0;
      EXPECT_LE(max_error_in_box(w, both, b.box, &inside), fine);
    }
  }
}

// The stream's bytes, split with a varint reader of the test's own (not wire.h's): each record is
// its size as a base-128 varint and then, byte for byte, the body /v1/patch sends for that patch.
TEST(ServerRegionTest, EachRecordIsThePatchBodyBehindItsSizeAsAVarint) {
  Client c(world().server.port());
  const Reply r = c.get(query(kBoxes[2].box, 100));
  ASSERT_EQ(r.status, 200);
  std::string_view rest = r.body;
  size_t records = 0;
  while (!rest.empty()) {
    uint64_t n = 0;
    size_t i = 0;
    for (int shift = 0;; shift += 7) {
      ASSERT_LT(i, rest.size()) << "a size cut short";
      ASSERT_LE(shift, 63);
      const auto byte = static_cast<uint8_t>(rest[i++]);
      n |= uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80) == 0) break;
    }
    ASSERT_LE(n, rest.size() - i) << "a record cut short";
    const std::string record(rest.substr(i, n));
    rest.remove_prefix(i + n);
    spherelet::v1::Patch p;
    ASSERT_TRUE(p.ParseFromString(record));
    const Reply body = c.get("/v1/patch/" + TriangleId::from_raw(p.id()).to_string());
    ASSERT_EQ(body.status, 200) << TriangleId::from_raw(p.id()).to_string();
    EXPECT_EQ(body.body, record) << TriangleId::from_raw(p.id()).to_string();
    ++records;
  }
  EXPECT_GT(records, 3u);
  EXPECT_EQ(r.header("x-spherelet-patch-count"), std::to_string(records));
}

TEST(ServerRegionTest, HaveEqualToMaxErrorIsAnEmptyStream) {
  Client c(world().server.port());
  const Reply r = c.get(query(kBoxes[2].box, 10, 10));
  EXPECT_EQ(r.status, 200);
  EXPECT_TRUE(r.body.empty());
  EXPECT_EQ(r.header("x-spherelet-patch-count"), "0");
}

TEST(ServerRegionTest, GzipStreamInflatesToTheSameRecords) {
  Client c(world().server.port());
  const std::string target = query(kBoxes[0].box, 10);
  const Reply plain = c.get(target);
  const Reply gz = c.get(target, {{"Accept-Encoding", "gzip"}});
  ASSERT_EQ(gz.status, 200);
  EXPECT_EQ(gz.header("content-encoding"), "gzip");
  std::string inflated;
  ASSERT_TRUE(gzip_decompress(gz.body, inflated));
  EXPECT_EQ(inflated, plain.body);
  EXPECT_NE(gz.header("etag"), plain.header("etag"));
  // An empty stream is still a valid gzip stream.
  const Reply empty = c.get(query(kBoxes[2].box, 10, 10), {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(gzip_decompress(empty.body, inflated));
  EXPECT_TRUE(inflated.empty());
}

TEST(ServerRegionTest, RegionEtagGivesNotModified) {
  Client c(world().server.port());
  const std::string target = query(kBoxes[2].box, 100);
  const Reply r = c.get(target);
  ASSERT_FALSE(r.header("etag").empty());
  const Reply again = c.get(target, {{"If-None-Match", r.header("etag")}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  EXPECT_EQ(c.get(query(kBoxes[2].box, 10), {{"If-None-Match", r.header("etag")}}).status, 200);
}

}  // namespace
}  // namespace spherelet::server::testing

namespace spherelet::server::testing {
namespace {

// With deep=1, a forest refined below its base level streams its deep patches after the base's,
// each one the /v1/patch body of its name, decodable into a subdivision and its gammas, and the
// stream's bound reaches the forest's tolerance; without it, nothing below the base level comes.
TEST(ServerDeepRegionTest, DeepStreamsCarryThePatchesBelowTheBaseLevel) {
  const auto& service = deep_test_service();
  const ForestHeader& h = service->header();
  ASSERT_TRUE(h.has_deep_levels());
  RunningServer server(test_options(), service);
  Client c(server.port());
  const LatLonBox himalaya{80, 25, 95, 35};
  const Reply r = c.get(query(himalaya, 0) + "&deep=1");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(std::stod(r.header("x-spherelet-bound")), h.tolerance);
  const auto patches = parse_stream(r.body);
  size_t deep = 0;
  int last_level = 0;
  for (const auto& p : patches) {
    const TriangleId id = TriangleId::from_raw(p.id());
    EXPECT_GE(id.level(), last_level) << "coarse to fine";
    last_level = id.level();
    if (id.level() < h.level) {
      EXPECT_TRUE(p.mask().empty());
      continue;
    }
    ++deep;
    EXPECT_EQ(p.first_level(), id.level() + 1);
    EXPECT_EQ(p.last_level(), id.level() + h.deep_band);
    std::vector<int64_t> q;
    std::string error;
    ASSERT_TRUE(decode_coefficients(bytes_of(p.coefficients()), p.coefficient_count(), q, &error))
        << error;
    const auto decoded =
        decode_deep_patch(base_shape(h.shape), id, h.deep_band, bytes_of(p.mask()), q, &error);
    ASSERT_TRUE(decoded) << TriangleId::from_raw(p.id()).to_string() << ": " << error;
    EXPECT_EQ(decoded->subdivided.front(), id);
    const Reply body = c.get("/v1/patch/" + TriangleId::from_raw(p.id()).to_string());
    ASSERT_EQ(body.status, 200) << TriangleId::from_raw(p.id()).to_string();
    EXPECT_EQ(body.body, p.SerializeAsString()) << TriangleId::from_raw(p.id()).to_string();
  }
  EXPECT_GT(deep, 10u);
  EXPECT_GT(last_level, h.level);
  // Without deep=1: the base alone, whose bound is the base's tolerance.
  const Reply base = c.get(query(himalaya, 0));
  ASSERT_EQ(base.status, 200);
  EXPECT_EQ(std::stod(base.header("x-spherelet-bound")), h.base_tolerance);
  for (const auto& p : parse_stream(base.body))
    EXPECT_LT(TriangleId::from_raw(p.id()).level(), h.level)
        << TriangleId::from_raw(p.id()).to_string();
  // have= works below the base level too: the holder of a coarser deep stream gets the rest.
  std::set<uint64_t> all, held;
  for (const auto& p : fetch(c, query(himalaya, 40) + "&deep=1")) all.insert(p.id());
  for (const auto& p : fetch(c, query(himalaya, 400) + "&deep=1")) held.insert(p.id());
  size_t rest = 0;
  for (const auto& p : fetch(c, query(himalaya, 40, 400) + "&deep=1")) {
    EXPECT_FALSE(held.count(p.id())) << TriangleId::from_raw(p.id()).to_string();
    EXPECT_TRUE(all.count(p.id())) << TriangleId::from_raw(p.id()).to_string();
    ++rest;
  }
  EXPECT_EQ(held.size() + rest, all.size());
  // /v1/info says how the deep patches are cut.
  const auto info = nlohmann::json::parse(c.get("/v1/info").body);
  EXPECT_EQ(info["deep_band"].get<int>(), h.deep_band);
  EXPECT_EQ(info["max_level"].get<int>(), h.deep_level);
}

TEST(ServerDeepRegionTest, DeepTakesZeroOrOneAndDeepNamesFinerThanTheForestAreRefused) {
  RunningServer server(test_options(), deep_test_service());
  Client c(server.port());
  for (const char* bad : {"2", "yes", "", "-1"}) {
    const Reply r = c.get(query({0, 0, 10, 10}, 100) + "&deep=" + bad);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_NE(r.body.find("deep"), std::string::npos) << r.body;
  }
  const Reply fine = c.get("/v1/patch/00-" + std::string(13, '0'));
  EXPECT_EQ(fine.status, 400) << fine.body;
  const Reply absent = c.get("/v1/patch/00-" + std::string(7, '0'));  // level 7, no deep patch
  EXPECT_EQ(absent.status, 404) << absent.body;
}

}  // namespace
}  // namespace spherelet::server::testing
