#include "spherelet/service/dataset.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace spherelet {

Dataset describe_dataset(const std::string& source) {
  std::string lower = source;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* grid : {"etopo5", "etopo20", "etopo40", "etopo60", "etopo120"}) {
    if (lower.find(grid) == std::string::npos) continue;
    std::string name = grid;
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return {name, name + ": NOAA National Geophysical Data Center", "public domain"};
  }
  // The file name without its folders and GDAL's driver prefix or subdataset suffix.
  std::string name = source;
  if (const size_t slash = name.find_last_of('/'); slash != std::string::npos) {
    name = name.substr(slash + 1);
  }
  if (const size_t quote = name.find('"'); quote != std::string::npos) name = name.substr(0, quote);
  return {name, name, "unknown"};
}

}  // namespace spherelet
