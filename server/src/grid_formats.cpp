#include "spherelet/server/grid_formats.h"

#include <geotiff/geotiff.h>
#include <geotiff/geovalues.h>
#include <geotiff/xtiffio.h>
#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

namespace spherelet::server {
namespace {

// GDAL's own TIFF tags: the metadata XML and the NODATA value (as text).
constexpr ttag_t kGdalMetadata = 42112;
constexpr ttag_t kGdalNodata = 42113;

// libtiff learns GDAL's two tags through its extender chain, once per process.
TIFFExtendProc previous_extender = nullptr;
void add_gdal_tags(TIFF* tif) {
  static const TIFFFieldInfo fields[] = {
      {kGdalMetadata, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDALMetadata")},
      {kGdalNodata, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDALNoDataValue")}};
  TIFFMergeFieldInfo(tif, fields, 2);
  if (previous_extender) previous_extender(tif);
}
void register_gdal_tags() {
  static std::once_flag once;
  std::call_once(once, [] { previous_extender = TIFFSetTagExtender(add_gdal_tags); });
}

// A TIFF file in memory, for TIFFClientOpen.
struct Memory {
  std::string bytes;
  toff_t at = 0;
};
tmsize_t read_proc(thandle_t h, void* buf, tmsize_t n) {
  auto* m = static_cast<Memory*>(h);
  const auto k = static_cast<tmsize_t>(std::min<toff_t>(
      static_cast<toff_t>(n), m->at < m->bytes.size() ? m->bytes.size() - m->at : 0));
  std::memcpy(buf, m->bytes.data() + m->at, static_cast<size_t>(k));
  m->at += static_cast<toff_t>(k);
  return k;
}
tmsize_t write_proc(thandle_t h, void* buf, tmsize_t n) {
  auto* m = static_cast<Memory*>(h);
  if (m->at + static_cast<toff_t>(n) > m->bytes.size())
    m->bytes.resize(m->at + static_cast<toff_t>(n));
  std::memcpy(m->bytes.data() + m->at, buf, static_cast<size_t>(n));
  m->at += static_cast<toff_t>(n);
  return n;
}
toff_t seek_proc(thandle_t h, toff_t off, int whence) {
  auto* m = static_cast<Memory*>(h);
  const toff_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->at : m->bytes.size();
  m->at = base + off;
  return m->at;
}
int close_proc(thandle_t) {
  return 0;
}
toff_t size_proc(thandle_t h) {
  return static_cast<Memory*>(h)->bytes.size();
}
int map_proc(thandle_t, void**, toff_t*) {
  return 0;
}
void unmap_proc(thandle_t, void*, toff_t) {}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string geotiff(const ElevationGrid& g, const LatLonBox& box, double max_error,
                    const std::string& units) {
  register_gdal_tags();
  Memory m;
  TIFF* tif = XTIFFClientOpen("grid.tif", "w", &m, read_proc, write_proc, seek_proc, close_proc,
                              size_proc, map_proc, unmap_proc);
  if (tif == nullptr) throw std::runtime_error("libtiff cannot open a file in memory");
  const std::unique_ptr<TIFF, void (*)(TIFF*)> closer(tif, XTIFFClose);
  const auto w = static_cast<uint32_t>(g.width), h = static_cast<uint32_t>(g.height);
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w);
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h);
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 32);
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
  TIFFSetField(tif, TIFFTAG_PREDICTOR, 3);  // floating-point: the deflate works on byte planes
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, std::max<uint32_t>(1, (64u << 10) / (4 * w)));
  const double dlon = box_width_degrees(box) / g.width, dlat = (box.north - box.south) / g.height;
  const double scale[3] = {dlon, dlat, 0};
  const double tie[6] = {0, 0, 0, box.west, box.north, 0};
  TIFFSetField(tif, TIFFTAG_GEOPIXELSCALE, 3, scale);
  TIFFSetField(tif, TIFFTAG_GEOTIEPOINTS, 6, tie);
  const std::string metadata = "<GDALMetadata><Item name=\"SPHERELET_BOUND\">" + number(g.bound) +
                               "</Item><Item name=\"SPHERELET_MAX_ERROR\">" + number(max_error) +
                               "</Item><Item name=\"UNITS\">" + units + "</Item></GDALMetadata>";
  TIFFSetField(tif, kGdalMetadata, metadata.c_str());
  TIFFSetField(tif, kGdalNodata, "nan");
  GTIF* gtif = GTIFNew(tif);
  if (gtif == nullptr) throw std::runtime_error("libgeotiff cannot write keys");
  GTIFKeySet(gtif, GTModelTypeGeoKey, TYPE_SHORT, 1, ModelTypeGeographic);
  GTIFKeySet(gtif, GTRasterTypeGeoKey, TYPE_SHORT, 1, RasterPixelIsArea);
  GTIFKeySet(gtif, GeographicTypeGeoKey, TYPE_SHORT, 1, GCS_WGS_84);
  GTIFWriteKeys(gtif);
  GTIFFree(gtif);
  std::vector<float> row(w);
  for (uint32_t r = 0; r < h; ++r) {
    for (uint32_t c = 0; c < w; ++c) row[c] = static_cast<float>(g.values[size_t{r} * w + c]);
    if (TIFFWriteScanline(tif, row.data(), r, 0) < 0) throw std::runtime_error("libtiff failed");
  }
  if (!TIFFFlush(tif)) throw std::runtime_error("libtiff failed to flush");
  return std::move(m.bytes);
}

// NumPy's format 1.0: magic, version, a little-endian header length, then a Python dict literal
// padded with spaces to a multiple of 64 bytes (ending in a newline), then the data.
std::string npy(const ElevationGrid& g) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(g.height) + ", " + std::to_string(g.width) + "), }";
  const size_t preamble = 10;  // magic (6), version (2), header length (2)
  header.append(64 - (preamble + header.size() + 1) % 64, ' ');
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  for (double v : g.values) {
    const auto f = static_cast<float>(v);
    char b[4];
    std::memcpy(b, &f, 4);  // little-endian hosts (x86-64, wasm, aarch64 as Debian builds it)
    out.append(b, 4);
  }
  return out;
}

std::string json_grid(const ElevationGrid& g, const LatLonBox& box, double max_error,
                      const std::string& units) {
  nlohmann::json values = nlohmann::json::array();
  for (double v : g.values)
    values.push_back(std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v));
  const nlohmann::json j = {{"bbox", {box.west, box.south, box.east, box.north}},
                            {"width", g.width},
                            {"height", g.height},
                            {"max_error", max_error},
                            {"bound", g.bound},
                            {"level", g.level},
                            {"units", units},
                            {"values", std::move(values)}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

std::optional<GridFormat> parse_grid_format(std::string_view name) {
  if (name == "geotiff") return GridFormat::kGeoTiff;
  if (name == "npy") return GridFormat::kNpy;
  if (name == "json") return GridFormat::kJsonValues;
  return std::nullopt;
}

std::string_view grid_content_type(GridFormat f) {
  switch (f) {
    case GridFormat::kGeoTiff:
      return "image/tiff; application=geotiff";
    case GridFormat::kNpy:
      return "application/octet-stream";
    case GridFormat::kJsonValues:
      return "application/json";
  }
  return "application/octet-stream";
}

std::string encode_grid(const ElevationGrid& g, const LatLonBox& box, double max_error,
                        const std::string& units, GridFormat f) {
  switch (f) {
    case GridFormat::kGeoTiff:
      return geotiff(g, box, max_error, units);
    case GridFormat::kNpy:
      return npy(g);
    case GridFormat::kJsonValues:
      return json_grid(g, box, max_error, units);
  }
  return {};
}

}  // namespace spherelet::server
