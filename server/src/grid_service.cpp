// Grids of a region (docs/http.md, "Grids"): a longitude/latitude box sampled at its cells'
// centres on the CPU pool, as GeoTIFF, .npy or JSON, its bound in X-Spherelet-Bound.

#include <cmath>
#include <cstdio>
#include <string>

#include "reply.h"
#include "services.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/grid_formats.h"
#include "spherelet/server/gzip.h"

namespace spherelet::server {

Reply grid(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({"bbox", "width", "height", "max_error", "format"});
  const LatLonBox box = parse_bbox(params.require("bbox"));
  if (const auto why = check_box(box)) throw bad_request("bad_parameter", "bbox: " + *why);
  const size_t limit = scope.state.options.max_grid_cells;
  const auto width = parse_count(params.require("width"), "width", 1, limit);
  const auto height = parse_count(params.require("height"), "height", 1, limit);
  if (width * height > limit) {
    throw ApiError(413, "grid_too_large",
                   std::to_string(width) + " x " + std::to_string(height) + " cells: at most " +
                       std::to_string(limit) + " in one grid (ask for fewer, or tile the box)");
  }
  double e = 0;
  if (const std::string* m = params.find("max_error")) e = parse_max_error(*m, "max_error");
  GridFormat format = GridFormat::kGeoTiff;
  if (const std::string* f = params.find("format")) {
    const auto parsed = parse_grid_format(*f);
    if (!parsed) throw bad_request("bad_parameter", "format: expected geotiff, npy or json");
    format = *parsed;
  }
  Reply reply = make_reply(req, Endpoint::kGrid, http::status::ok);
  reply.response.set(http::field::content_type, bsv(grid_content_type(format)));
  reply.response.set(http::field::cache_control, bsv(cache_life(scope, kRevalidate)));
  reply.response.set(http::field::vary, "Accept-Encoding");
  const bool gzip = format != GridFormat::kGeoTiff &&  // deflated inside already
                    accepts_gzip(header(req, http::field::accept_encoding));
  reply.finish = [service = scope.forest->service, box, width, height, e, format, gzip](Reply& r) {
    const ElevationGrid g =
        box_grid(*service, box, static_cast<int>(width), static_cast<int>(height), e);
    r.response.body() = encode_grid(g, box, e, service->header().units, format);
    r.response.set("X-Spherelet-Bound", bound_text(g.bound));
    if (gzip && r.response.body().size() >= kGzipMin) {
      r.response.set(http::field::content_encoding, "gzip");
      r.response.body() = gzip_compress(r.response.body());
    }
  };
  return reply;
}

}  // namespace spherelet::server
