#include "spherelet/ingest/raster.h"

#include <cpl_error.h>
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <gdalwarper.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>

namespace spherelet::ingest {
namespace {

// GDAL reports through a global handler; while we read, its messages are collected, not printed.
class QuietGdal {
 public:
  QuietGdal() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;

  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m != nullptr && *m != '\0' ? std::string(": ") + m : std::string();
  }
};

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(GDALDataset::ToHandle(d)); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

std::nullopt_t fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return std::nullopt;
}

std::string crs_name(const OGRSpatialReference& srs) {
  const char* name = srs.GetName();
  return name != nullptr ? name : "an unnamed CRS";
}

// The raster as read: the file itself, or a warped view of it (which needs the file kept open).
struct Source {
  Dataset file;
  Dataset warped;
  GDALDataset* get() const { return warped ? warped.get() : file.get(); }
};

constexpr double kWarpNoData = -1.0e30;

// The body of a CRS's ellipsoid (body.h); none when its semi-axes cannot be read.
std::optional<Body> body_of(const OGRSpatialReference& srs) {
  OGRErr e1 = OGRERR_NONE, e2 = OGRERR_NONE;
  const double a = srs.GetSemiMajor(&e1), b = srs.GetSemiMinor(&e2);
  const char* ellipsoid = srs.GetAttrValue("SPHEROID");
  if (ellipsoid == nullptr) ellipsoid = srs.GetAttrValue("ELLIPSOID");
  if (e1 != OGRERR_NONE || e2 != OGRERR_NONE || !(a > 0) || !(b > 0)) return std::nullopt;
  return body_of_ellipsoid(a, b, ellipsoid != nullptr ? ellipsoid : "");
}

// Rasters in a projected CRS are warped to longitude/latitude on their own body (the CRS's own
// geographic CRS, never another body's: PROJ refuses that, and it would mean nothing); a raster
// without a CRS is taken to be geographic already (ETOPO's netCDF files carry none). Returns a
// note for the description, or nullopt when the CRS cannot be handled.
std::optional<std::string> make_geographic(Source& src, const std::string& path,
                                           std::string* error) {
  const OGRSpatialReference* srs = src.file->GetSpatialRef();
  if (srs == nullptr) return std::string("no CRS given, taken as longitude/latitude");
  if (srs->IsGeographic()) return "geographic CRS " + crs_name(*srs);
  std::unique_ptr<OGRSpatialReference> geographic(srs->CloneGeogCS());
  if (!geographic) {
    fail(error, path + ": " + crs_name(*srs) + " has no geographic CRS to bring it to" +
                    QuietGdal::last());
    return std::nullopt;
  }
  geographic->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  char* wkt = nullptr;
  geographic->exportToWkt(&wkt);
  // Pixels of the warped grid that no source pixel reaches are marked NODATA (and so filled from
  // their neighbours), instead of the warper's default zeros, which would be cliffs.
  GDALWarpOptions* options = GDALCreateWarpOptions();
  options->nBandCount = 1;
  options->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  options->panSrcBands[0] = 1;
  options->panDstBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  options->panDstBands[0] = 1;
  options->padfDstNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  options->padfDstNoDataReal[0] = kWarpNoData;
  options->papszWarpOptions = CSLSetNameValue(options->papszWarpOptions, "INIT_DEST", "NO_DATA");
  GDALDatasetH warped = GDALAutoCreateWarpedVRTEx(GDALDataset::ToHandle(src.file.get()), nullptr,
                                                  wkt, GRA_Bilinear, 0.125, options, nullptr);
  GDALDestroyWarpOptions(options);
  CPLFree(wkt);
  if (warped == nullptr) {
    fail(error, path + ": cannot reproject from " + crs_name(*srs) + " to longitude/latitude" +
                    QuietGdal::last());
    return std::nullopt;
  }
  src.warped.reset(GDALDataset::FromHandle(warped));
  return "reprojected from " + crs_name(*srs) + " to " + crs_name(*geographic);
}

// More than this many samples (4 GB of doubles) is refused with a message, not a bad_alloc.
constexpr uint64_t kMaxSamples = uint64_t{1} << 29;

// Rows centred within a tenth of a sample of a pole are put exactly on it, so that the pole row is
// recognised, collapsed to one value and reached by the sampler.
void snap_to_poles(Raster& r) {
  const double tolerance = 0.1 * std::abs(r.dlat);
  const double end = r.lat_of_row(r.height - 1);
  const double first =
      std::abs(std::abs(r.lat0) - 90) < tolerance ? std::copysign(90.0, r.lat0) : r.lat0;
  const double last = std::abs(std::abs(end) - 90) < tolerance ? std::copysign(90.0, end) : end;
  r.lat0 = first;
  r.dlat = (last - first) / (r.height - 1);
}

// NODATA, netCDF's missing and fill values, and non-finite numbers all mark a missing sample.
std::vector<double> missing_markers(GDALRasterBand* band) {
  std::vector<double> markers;
  int has = 0;
  const double nodata = band->GetNoDataValue(&has);
  if (has) markers.push_back(nodata);
  for (const char* key : {"missing_value", "_FillValue"}) {
    if (const char* v = band->GetMetadataItem(key); v != nullptr) markers.push_back(std::atof(v));
  }
  return markers;
}

bool is_missing(double v, const std::vector<double>& markers) {
  if (!std::isfinite(v)) return true;
  for (double m : markers) {
    // Markers such as -1e34 survive a float32 round trip only approximately.
    if (v == m || std::abs(v - m) <= 1e-6 * std::abs(m)) return true;
  }
  return false;
}

// Fills missing samples by GDAL's inverse-distance interpolation from the valid ones around them,
// so that a hole takes the values of its rim instead of a spike.
bool fill_missing(Raster& r, const std::vector<bool>& missing) {
  constexpr double kHole = -1.0e300;
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  if (mem == nullptr) return false;
  Dataset tmp(mem->Create("", r.width, r.height, 1, GDT_Float64, nullptr));
  if (!tmp) return false;
  GDALRasterBand* band = tmp->GetRasterBand(1);
  std::vector<double> data = r.values;
  for (size_t i = 0; i < data.size(); ++i) {
    if (missing[i]) data[i] = kHole;
  }
  band->SetNoDataValue(kHole);
  if (band->RasterIO(GF_Write, 0, 0, r.width, r.height, data.data(), r.width, r.height, GDT_Float64,
                     0, 0, nullptr) != CE_None) {
    return false;
  }
  const double reach = std::max(r.width, r.height);
  if (GDALFillNodata(band, nullptr, reach, 0, 0, nullptr, nullptr, nullptr) != CE_None) {
    return false;
  }
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height,
                     GDT_Float64, 0, 0, nullptr) != CE_None) {
    return false;
  }
  return std::none_of(r.values.begin(), r.values.end(), [](double v) { return v == kHole; });
}

// A grid-registered global raster repeats its first column at +360 degrees: drop the copy. The
// spacing of files that store coordinates in float32 is off in the sixth digit (ETOPO5's is
// 0.083334105 for 1/12), so coverage is judged to within a tenth of a sample and a raster that
// wraps gets the exact spacing 360 / width, which keeps its seam where it belongs.
void drop_duplicate_column(Raster& r) {
  const double tolerance = 0.1 * std::abs(r.dlon);
  if (r.width > 2 && std::abs(std::abs(r.dlon) * (r.width - 1) - 360) < tolerance) {
    std::vector<double> kept;
    kept.reserve(static_cast<size_t>(r.width - 1) * r.height);
    for (int row = 0; row < r.height; ++row) {
      for (int col = 0; col + 1 < r.width; ++col) kept.push_back(r.at(row, col));
    }
    r.values = std::move(kept);
    --r.width;
  }
  r.wraps = std::abs(std::abs(r.dlon) * r.width - 360) < tolerance;
  if (r.wraps) r.dlon = std::copysign(360.0 / r.width, r.dlon);
}

// All samples of a row centred on a pole stand for one point: give them their mean (of the valid
// ones: a row with a hole kept as NaN is one point with the others' value, a row of holes a hole).
void collapse_pole_rows(Raster& r) {
  for (int row : {0, r.height - 1}) {
    if (std::abs(std::abs(r.lat_of_row(row)) - 90) > 1e-9) continue;  // see snap_to_poles
    double* first = &r.values[static_cast<size_t>(row) * r.width];
    double sum = 0;
    int valid = 0;
    for (const double* v = first; v != first + r.width; ++v) {
      if (std::isnan(*v)) continue;
      sum += *v;
      ++valid;
    }
    std::fill(first, first + r.width, valid > 0 ? sum / valid : std::nan(""));
  }
}

void normalise_columns(Raster& r) {
  if (r.dlon > 0) return;
  for (int row = 0; row < r.height; ++row) {
    double* first = &r.values[static_cast<size_t>(row) * r.width];
    std::reverse(first, first + r.width);
  }
  r.lon0 += (r.width - 1) * r.dlon;
  r.dlon = -r.dlon;
}

}  // namespace

std::optional<Raster> load_raster(const std::string& path, std::string* error,
                                  const LoadOptions& options) {
  QuietGdal quiet;
  Source src;
  src.file.reset(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR));
  if (!src.file) return fail(error, path + " is not a raster GDAL can read" + QuietGdal::last());
  if (src.file->GetRasterCount() < 1) return fail(error, path + " has no raster band");
  const auto crs_note = make_geographic(src, path, error);
  if (!crs_note) return std::nullopt;
  GDALDataset* ds = src.get();
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None) {
    return fail(error, path + " has no georeferencing (no geotransform)");
  }
  if (gt[2] != 0 || gt[4] != 0) return fail(error, path + " is a rotated grid; not supported");
  Raster r;
  r.width = ds->GetRasterXSize();
  r.height = ds->GetRasterYSize();
  if (r.width < 2 || r.height < 2) return fail(error, path + " is smaller than 2 x 2 samples");
  // GDAL's geotransform describes pixel corners for either registration, so centres are half a
  // pixel in; a grid-registered file's centres then sit on its coordinates (e.g. the poles).
  r.dlon = gt[1];
  r.dlat = gt[5];
  r.lon0 = gt[0] + 0.5 * gt[1];
  r.lat0 = gt[3] + 0.5 * gt[5];
  if (static_cast<uint64_t>(r.width) * static_cast<uint64_t>(r.height) > kMaxSamples) {
    return fail(error, path + " has " + std::to_string(r.width) + " x " + std::to_string(r.height) +
                           " samples, more than the " + std::to_string(kMaxSamples) +
                           " this reader holds in memory");
  }
  // A tenth of a sample of slack: files with float32 coordinates are off in the sixth digit.
  const double lat_end = r.lat_of_row(r.height - 1);
  const double reach = std::max(std::abs(r.lat0), std::abs(lat_end));
  if (reach > 90 + 0.1 * std::abs(r.dlat)) {
    return fail(error, path + " does not have longitude/latitude coordinates (latitudes reach " +
                           std::to_string(reach) + ")");
  }
  if (std::abs(r.dlon) * (r.width - 1) > 360 + 0.1 * std::abs(r.dlon)) {
    return fail(error, path + " does not have longitude/latitude coordinates (its columns span " +
                           std::to_string(std::abs(r.dlon) * (r.width - 1)) + " degrees)");
  }
  snap_to_poles(r);
  GDALRasterBand* band = ds->GetRasterBand(1);
  r.values.resize(static_cast<size_t>(r.width) * r.height);
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height,
                     GDT_Float64, 0, 0, nullptr) != CE_None) {
    return fail(error, path + ": reading the samples failed" + QuietGdal::last());
  }
  std::vector<double> markers = missing_markers(band);
  if (src.warped) markers.push_back(kWarpNoData);
  // Packed files store heights as raw * scale + offset.
  int has_scale = 0, has_offset = 0;
  const double scale = band->GetScale(&has_scale), offset = band->GetOffset(&has_offset);
  std::vector<bool> missing(r.values.size());
  size_t holes = 0;
  for (size_t i = 0; i < r.values.size(); ++i) {
    missing[i] = is_missing(r.values[i], markers);
    holes += missing[i];
    if (missing[i] && options.keep_holes) r.values[i] = std::nan("");
    if (!missing[i] && (has_scale || has_offset)) {
      r.values[i] = r.values[i] * (has_scale ? scale : 1.0) + (has_offset ? offset : 0.0);
    }
  }
  if (holes == r.values.size()) return fail(error, path + " holds no valid sample");
  if (options.keep_holes) {
    r.missing = holes;
  } else if (holes > 0) {
    r.filled = holes;
    if (!fill_missing(r, missing)) {
      return fail(error, path + ": filling " + std::to_string(holes) + " missing samples failed" +
                             QuietGdal::last());
    }
  }
  normalise_columns(r);
  drop_duplicate_column(r);
  collapse_pole_rows(r);
  if (const OGRSpatialReference* srs = src.file->GetSpatialRef()) r.body = body_of(*srs);
  // (A CRS without readable semi-axes says no body: --body may name it.)
  const char* units = band->GetUnitType();
  r.description = path + " (" + ds->GetDriver()->GetDescription() + ", " + std::to_string(r.width) +
                  " x " + std::to_string(r.height) + ", " + *crs_note +
                  (units != nullptr && *units != '\0' ? std::string(", ") + units : "") + ")";
  return r;
}

bool fill_holes(Raster& raster, std::string* error) {
  if (raster.missing == 0) return true;
  std::vector<bool> missing(raster.values.size());
  for (size_t i = 0; i < missing.size(); ++i) missing[i] = std::isnan(raster.values[i]);
  const QuietGdal quiet;
  if (!fill_missing(raster, missing)) {
    if (error) *error = raster.description + ": filling its holes failed" + QuietGdal::last();
    return false;
  }
  raster.filled += raster.missing;
  raster.missing = 0;
  return true;
}

}  // namespace spherelet::ingest

namespace spherelet::ingest {
namespace {

// One axis of the halving: `n` samples spaced `d` apart from `first`.
struct Axis {
  int n;
  double first, d;
  bool wraps;
};

// How an axis halves: an even count averages neighbouring pairs (the new centres fall between the
// old, so pixel-registered cells keep their extent, poles included); an odd count keeps every
// second sample after a [1/4 1/2 1/4] tent (grid-registered, keeping both ends, e.g. the poles).
struct Halving {
  bool pairs;
  Axis out;
};

Halving halving(const Axis& a) {
  if (a.n % 2 == 0) return {true, {a.n / 2, a.first + 0.5 * a.d, 2 * a.d, a.wraps}};
  return {false, {(a.n + 1) / 2, a.first, 2 * a.d, false}};
}

// The halved value at new index i of a line of samples read through `at(k)`.
template <typename At>
double halved(const Halving& h, const Axis& a, int i, At at) {
  if (h.pairs) return 0.5 * (at(2 * i) + at(2 * i + 1));
  auto clamped = [&](int k) {
    if (a.wraps) return at((k + a.n) % a.n);
    return at(std::clamp(k, 0, a.n - 1));
  };
  return 0.25 * clamped(2 * i - 1) + 0.5 * clamped(2 * i) + 0.25 * clamped(2 * i + 1);
}

}  // namespace

Raster halve_resolution(const Raster& r) {
  const Axis cols{r.width, r.lon0, r.dlon, r.wraps}, rows{r.height, r.lat0, r.dlat, false};
  const Halving hc = halving(cols), hr = halving(rows);
  if (r.wraps && !hc.pairs) {
    throw std::invalid_argument("cannot halve a raster that wraps with an odd number (" +
                                std::to_string(r.width) + ") of columns");
  }
  if (hc.out.n < 2 || hr.out.n < 2) {
    throw std::invalid_argument("a " + std::to_string(r.width) + " x " + std::to_string(r.height) +
                                " raster is too small to halve");
  }
  // Along rows into a temporary, then along columns.
  std::vector<double> by_row(static_cast<size_t>(hc.out.n) * r.height);
  for (int row = 0; row < r.height; ++row) {
    for (int i = 0; i < hc.out.n; ++i) {
      by_row[static_cast<size_t>(row) * hc.out.n + i] =
          halved(hc, cols, i, [&](int k) { return r.at(row, k); });
    }
  }
  Raster out;
  out.width = hc.out.n;
  out.height = hr.out.n;
  out.lon0 = hc.out.first;
  out.dlon = hc.out.d;
  out.lat0 = hr.out.first;
  out.dlat = hr.out.d;
  out.wraps = hc.out.wraps;
  out.filled = r.filled;
  out.values.resize(static_cast<size_t>(out.width) * out.height);
  for (int i = 0; i < out.height; ++i) {
    for (int col = 0; col < out.width; ++col) {
      out.values[static_cast<size_t>(i) * out.width + col] = halved(
          hr, rows, i, [&](int k) { return by_row[static_cast<size_t>(k) * out.width + col]; });
    }
  }
  collapse_pole_rows(out);
  out.description = r.description + ", halved to " + std::to_string(out.width) + " x " +
                    std::to_string(out.height);
  return out;
}

}  // namespace spherelet::ingest
