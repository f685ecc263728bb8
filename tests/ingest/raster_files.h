#pragma once

// Small rasters written with GDAL for the ingest tests, in a temporary folder removed afterwards.

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace spherelet::ingest {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "spherelet-XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Writes a one-band GeoTIFF whose sample (row, col) holds f(lat, lon) at its centre, in the CRS
// `epsg` (4326 by default, 0 for none), with `hole(row, col)` samples set to `nodata`.
inline void write_geotiff(const std::string& path, int width, int height, std::array<double, 6> gt,
                          const std::function<double(double, double)>& f,
                          GDALDataType type = GDT_Float32, std::optional<double> nodata = {},
                          const std::function<bool(int, int)>& hole = {}, int epsg = 4326) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = driver->Create(path.c_str(), width, height, 1, type, nullptr);
  ds->SetGeoTransform(gt.data());
  if (epsg != 0) {
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
  }
  std::vector<double> values(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const double lon = gt[0] + (col + 0.5) * gt[1], lat = gt[3] + (row + 0.5) * gt[5];
      const bool missing = hole && hole(row, col);
      values[static_cast<size_t>(row) * width + col] = missing ? *nodata : f(lat, lon);
    }
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (nodata) band->SetNoDataValue(*nodata);
  const CPLErr written = band->RasterIO(GF_Write, 0, 0, width, height, values.data(), width, height,
                                        GDT_Float64, 0, 0, nullptr);
  GDALClose(GDALDataset::ToHandle(ds));
  if (written != CE_None) throw std::runtime_error("could not write the test raster " + path);
}

// Mars's CRSs as the USGS and the IAU give them for MOLA: the Mars 2000 sphere (3,396,190 m) in
// longitude/latitude, and an equirectangular projection on it (metres at the equator).
inline constexpr const char* kMarsGeographic = "+proj=longlat +R=3396190 +no_defs +type=crs";
inline constexpr const char* kMarsEquirectangular =
    "+proj=eqc +lat_ts=0 +lon_0=0 +x_0=0 +y_0=0 +R=3396190 +units=m +no_defs +type=crs";

// Gives the GeoTIFF at `path` the CRS `text` (anything OGRSpatialReference::SetFromUserInput
// takes: PROJ strings, WKT, EPSG:n).
inline void set_crs(const std::string& path, const char* text) {
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
  if (ds == nullptr) throw std::runtime_error("cannot reopen " + path);
  OGRSpatialReference srs;
  const bool ok = srs.SetFromUserInput(text) == OGRERR_NONE && ds->SetSpatialRef(&srs) == CE_None;
  GDALClose(GDALDataset::ToHandle(ds));
  if (!ok) throw std::runtime_error(std::string("cannot set the CRS ") + text);
}

}  // namespace spherelet::ingest
