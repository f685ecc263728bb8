#pragma once

// What a forest's source is, for the attribution and licence that map clients show (TileJSON,
// /v1/info): recognised from the source name the build recorded (ForestHeader::source).

#include <string>

namespace spherelet {

struct Dataset {
  std::string name;         // e.g. "ETOPO5"
  std::string attribution;  // who made it, as a map's attribution line
  std::string licence;
};

// The ETOPO family (ETOPO5 and the coarser grids Debian's ferret-datasets ships, from NOAA's
// National Geophysical Data Center, in the public domain) by name; anything else by its file name,
// with its licence unknown.
Dataset describe_dataset(const std::string& source);

}  // namespace spherelet
