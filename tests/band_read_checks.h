// The disk pipeline on the limb band's pixels alone (a reader's
// ReadOptions::wanted, every other pixel 0) against the whole image: the same
// counts and the same values and sigmas to the bit.
#pragma once

#include <gtest/gtest.h>

#include "limbus/disk/disk_pipeline.h"

namespace limbus::test {

inline void ExpectSameAsWholeImage(const DiskReport& whole, const DiskReport& band_only) {
  EXPECT_EQ(band_only.segmentation.region, "limb band");
  EXPECT_EQ(band_only.counts, whole.counts);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(band_only.estimate.value[k], whole.estimate.value[k]) << kCorrectionNames[k];
    EXPECT_EQ(band_only.estimate.sigma[k], whole.estimate.sigma[k]) << kCorrectionNames[k];
  }
}

}  // namespace limbus::test
