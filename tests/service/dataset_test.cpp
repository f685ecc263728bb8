#include "spherelet/service/dataset.h"

#include <gtest/gtest.h>

namespace spherelet {
namespace {

TEST(Dataset, TheEtopoGridsAreNoaasAndPublicDomain) {
  const Dataset d = describe_dataset("NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE");
  EXPECT_EQ(d.name, "ETOPO5");
  EXPECT_NE(d.attribution.find("NOAA"), std::string::npos);
  EXPECT_EQ(d.licence, "public domain");
  EXPECT_EQ(describe_dataset("/data/ETOPO60.nc").name, "ETOPO60");
}

TEST(Dataset, AnythingElseIsNamedByItsFileWithItsLicenceUnknown) {
  const Dataset d = describe_dataset("/srv/dem/alps.tif");
  EXPECT_EQ(d.name, "alps.tif");
  EXPECT_EQ(d.licence, "unknown");
  EXPECT_EQ(describe_dataset("NETCDF:\"/x/gebco.nc\":elevation").name, "gebco.nc");
}

}  // namespace
}  // namespace spherelet
