#pragma once

// ClientCore: what a client (the browser's Web Worker, through WebAssembly) holds of a served
// forest: the patches it was sent, the sparse restricted forest they refine (section 4.1) and the
// synthesis of their coefficients on it with the core's SparseTransform, as a crack-free mesh.
//
// The same C++ is compiled twice: by em++ into the .wasm the web client loads (client_api.cpp's C
// functions) and natively (spherelet_client, and the tool client_tool.cpp), so tests compare both
// on the same patches. Nothing here throws on bad input: malformed patches and info are refused
// with one sentence and change nothing (em++ builds without exception catching).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/sparse_transform.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/triangle_id.h"

namespace spherelet::client {

// The part of /v1/info a client needs (proto/spherelet/v1/info.proto).
struct ClientInfo {
  ShapeKind shape = ShapeKind::kIcosahedron;
  Basis basis = Basis::kButterfly;
  int level = 0;  // finest level L
  int band = 0;   // levels per patch band
  double quantum = 1;
  std::vector<double> root_lambda;  // one per base vertex
  // Where the lifted bases take their integrals (basis.h, section 3.5): the rule the forest was
  // built with. The local rules (kLocal, kLocalRefined) are reproduced exactly by a sparse client,
  // from triangle ids; with kFinest the client lifts with SparseTransform's local approximation
  // of the dense weights.
  LiftingIntegrals lifting = LiftingIntegrals::kFinest;
  // Levels per deep patch (Info.deep_band; 0: the forest has no levels below `level`).
  int deep_band = 0;
};

// Nullopt when `info` is one a client can synthesise, else why not.
std::optional<std::string> check_info(const ClientInfo& info);

// One decoded Patch message (proto/spherelet/v1/patch.proto); the bytes are only read.
struct PatchInput {
  TriangleId id;
  int first_level = 0, last_level = 0;
  uint32_t coefficient_count = 0;
  double quantum = 0;
  std::span<const uint8_t> coefficients;
  // A deep patch (id's level >= ClientInfo::level; deep_patch.h): its subdivision mask.
  std::span<const uint8_t> mask;
};

// The synthesised surface: every vertex of the sparse forest, and the drawn leaves as triangles,
// where a leaf next to finer neighbours is fanned through the hanging midpoints on its edges. The
// drawn leaves are the held patches' bands: a triangle is drawn subdivided when the client holds
// the patch of that subdivision's band (a triangle the restriction alone refined is drawn whole),
// so every leaf is at a patch level or the finest, where the bounds the server sends hold.
// Below the base level L the held deep patches refine the drawn leaves of level L with the Linear
// prediction (deep_patch.h): their vertices follow the forest's in every array.
struct Mesh {
  std::vector<float> positions;   // unit vectors, x y z per vertex
  std::vector<double> points;     // the same unrounded (x y z per vertex)
  std::vector<float> heights;     // the forest's units, per vertex
  std::vector<double> values;     // the same heights unrounded (for tests against native runs)
  std::vector<uint32_t> indices;  // three per triangle, counter-clockwise from outside
  std::vector<uint8_t> levels;    // per vertex, the level it is new at (0: the base shape's)
  int deepest_level = 0;          // of the drawn leaves
  uint64_t drawn_leaves = 0;
};

struct Stats {
  uint64_t coefficients = 0;  // gammas held (the sum of the held patches' counts)
  uint64_t patches = 0;
  uint64_t vertices = 0;
  uint64_t triangles = 0;     // of the last mesh
  uint64_t drawn_leaves = 0;  // of the last mesh, before fanning
  uint64_t bytes_held = 0;
};

class ClientCore {
 public:
  // REQUIRES: check_info(info) is nullopt.
  explicit ClientCore(ClientInfo info);
  ~ClientCore();
  ClientCore(const ClientCore&) = delete;
  ClientCore& operator=(const ClientCore&) = delete;

  const ClientInfo& info() const { return info_; }

  // Refines the forest so that the patch's vertices exist and stores its gammas. False with the
  // reason in *error, and nothing changed, when the patch is not one of this forest (a triangle
  // the shape lacks or not at a patch level, wrong levels, a coefficient count other than its
  // triangle's, a bad quantum) or its bytes do not decode. A patch already held is replaced. A
  // deep patch (level >= L) is kept and drawn once the patches above it are held.
  bool apply_patch(const PatchInput& patch, std::string* error);
  // Drops the patch of `id` and every held patch inside it, then rebuilds the forest from the
  // rest. Returns how many patches were dropped (0: nothing changes).
  size_t remove_patch(TriangleId id);

  // The synthesis of what is held, at every vertex of the forest.
  const Mesh& synthesise();
  // The held surface at p as the mesh draws it: interpolated (point_evaluation.h's gnomonic
  // weights) in the piece of p's leaf that the mesh draws, from its corners' values, each walked
  // from the held coefficients in O(level) by core's point synthesis (no whole synthesis needed).
  // NaN outside the shape or for a non-finite point.
  double elevation(LatLon p);

  // The synthesis alone (SparseTransform::synthesise on a copy of the coefficients), for the
  // benchmark: the number of coefficients synthesised.
  size_t synthesise_values(std::vector<double>& lambda);
  Stats stats() const;
  const SparseForest& forest() const { return *forest_; }
  // The unit vector of vertex v of the last mesh: the forest's, then those below L. REQUIRES: v <
  // the last mesh's vertex count.
  const Vec3& position(uint32_t v) const;

 private:
  struct HeldPatch {
    std::vector<uint8_t> coefficients;  // as sent, decoded again on a rebuild
    uint32_t count = 0;
    double quantum = 0;
    int last_level = 0;
  };

  struct DeepMesh;
  bool validate(const PatchInput& p, std::vector<int64_t>& q, std::string* error);
  bool apply_deep_patch(const PatchInput& p, std::string* error);
  void build_deep(const std::vector<uint32_t>& base_leaves);
  void collect_deep(TriangleId id, std::vector<std::array<uint32_t, 3>>& leaves);
  std::optional<std::array<uint32_t, 3>> deep_leaf(TriangleId id, const Vec3& u) const;
  uint32_t deep_midpoint(const DeepPatch& patch, TriangleId face, int edge, uint32_t x, uint32_t y);
  std::optional<uint32_t> mesh_midpoint(uint32_t x, uint32_t y) const;
  void refine_band(TriangleId id, int last_level);
  void store_gammas(TriangleId id, int last_level, std::span<const int64_t> q, double quantum);
  void rebuild();
  const SparseTransform& transform();
  void build_mesh();
  class HeldCoefficients;
  template <typename Emit>
  void split_leaf(uint32_t a, uint32_t b, uint32_t c, unsigned real, Emit& emit) const;
  void emit_leaf(uint32_t a, uint32_t b, uint32_t c);
  std::optional<uint32_t> midpoint(TriangleId owner, int edge) const;
  bool drawn_subdivided(uint32_t t) const;
  void collect_drawn(uint32_t t, std::vector<uint32_t>& leaves) const;
  Corner deepest_corner(uint32_t v);

  ClientInfo info_;
  std::unique_ptr<SparseForest> forest_;
  std::unique_ptr<IdGeometryCache> geometry_;
  std::unique_ptr<SparseTransform> transform_;
  std::vector<double> gamma_;  // per forest vertex: lambda_0 at base vertices, gammas elsewhere
  std::map<uint64_t, HeldPatch> patches_;
  std::map<uint64_t, DeepPatch> deep_patches_;  // by id
  std::unique_ptr<DeepMesh> deep_;              // the last mesh's vertices below L
  uint64_t held_coefficients_ = 0, held_bytes_ = 0;
  Mesh mesh_;
  std::vector<double> lambda_;      // the last synthesis
  std::vector<int> patch_levels_;   // of info_.level and info_.band
  std::vector<bool> drawn_vertex_;  // per vertex: a corner of a drawn leaf (the last mesh)
  bool synthesised_ = false;
};

}  // namespace spherelet::client
