// The segmentation's examined region (PixelRegion), the limb band against the
// full frame, and the band's fall-back when the limb is not where it should be.
#include "limbus/disk/segmentation.h"

#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"

namespace limbus {
namespace {

TEST(PixelRegion, SpansIndexAndTheTwoSidesOfTheBand) {
  // Line 2: inside the outer curve columns 1..8, inside the inner one 3..5:
  // spans [1, 3) and [6, 9). Line 3: outer only, running off the frame's right.
  std::vector<PixelRegion::Line> lines(5);
  lines[2] = {1, 8, 3, 5};
  lines[3] = {2, 14, 0, -1};
  const PixelRegion r = PixelRegion::Band(10, 5, lines);
  EXPECT_FALSE(r.full_frame());
  ASSERT_EQ(r.SpanCount(2), 2);
  EXPECT_EQ(r.SpanAt(2, 0).begin, 1);
  EXPECT_EQ(r.SpanAt(2, 0).end, 3);
  EXPECT_EQ(r.SpanAt(2, 1).begin, 6);
  EXPECT_EQ(r.SpanAt(2, 1).end, 9);
  ASSERT_EQ(r.SpanCount(3), 1);
  EXPECT_EQ(r.SpanAt(3, 0).end, 10);  // clipped to the frame
  EXPECT_EQ(r.size(), 2u + 3u + 8u);
  EXPECT_EQ(r.Index(1, 2), 0);
  EXPECT_EQ(r.Index(6, 2), 2);
  EXPECT_EQ(r.Index(2, 3), 5);
  EXPECT_EQ(r.Index(4, 2), -1);   // inside the inner curve
  EXPECT_EQ(r.Index(10, 3), -1);  // off the frame
  EXPECT_TRUE(r.WithinInner(4, 2));
  EXPECT_FALSE(r.BeyondOuter(4, 2));
  EXPECT_TRUE(r.BeyondOuter(0, 2));
  EXPECT_TRUE(r.BeyondOuter(9, 2));
  EXPECT_TRUE(r.BeyondOuter(5, 0));    // a line without band pixels is all beyond the outer curve
  EXPECT_FALSE(r.BeyondOuter(1, 2));   // in the region: neither side
  EXPECT_FALSE(r.WithinInner(-1, 2));  // off the frame: neither side
  const PixelRegion f = PixelRegion::FullFrame(7, 3);
  EXPECT_EQ(f.size(), 21u);
  EXPECT_EQ(f.Index(4, 2), 18);
}

// The band examines a tenth of the frame and finds the same limb: the kept
// points and the corrections as the full frame's, the difference far inside
// their sigma (the same pixels, labelled with a slightly different threshold).
TEST(Segmentation, TheLimbBandFindsTheFullFramesLimb) {
  const SimulatedDisk sim = SimulateDisk(test::SmallScenario());
  const DiskReport band = RunDiskPipeline(sim.image, sim.metadata);
  DiskPipelineOptions full_options;
  full_options.limb_band = false;
  const DiskReport full = RunDiskPipeline(sim.image, sim.metadata, full_options);
  EXPECT_EQ(band.segmentation.region, "limb band");
  EXPECT_TRUE(band.segmentation.region_note.empty()) << band.segmentation.region_note;
  EXPECT_EQ(full.segmentation.region, "full frame");
  const double frame = static_cast<double>(sim.image.total());
  EXPECT_LT(band.segmentation.region_pixels, 0.2 * frame);
  EXPECT_EQ(full.segmentation.region_pixels, static_cast<long long>(frame));
  const double kept_band = band.counts.at(PointFlag::kKept), kept_full = full.counts.at(PointFlag::kKept);
  EXPECT_NEAR(kept_band / kept_full, 1.0, 0.02);
  for (std::size_t k : {0u, 1u, 3u}) {  // pitch, roll, altitude
    const double sigma = band.estimate.sigma[k];
    EXPECT_LT(std::abs(band.estimate.value[k] - full.estimate.value[k]), 0.5 * sigma) << kCorrectionNames[k];
  }
}

// A band narrower than the truth's pointing error cuts the limb: the full
// frame is segmented instead, and the summary says why.
TEST(Segmentation, ALimbOutsideTheBandFallsBackToTheFullFrame) {
  DiskScenario sc = test::SmallScenario();
  sc.truth.attitude_error.roll_rad = RadFromArcsec(700.0);  // 10 px at 69"/px
  const SimulatedDisk sim = SimulateDisk(sc);
  const ImagingGeometry g = sim.metadata.Geometry();
  const BodyEllipsoid& body = sim.metadata.body;
  SegmentationOptions o;
  // Metres per pixel at the limb on the auxiliary plane, where the band's width is set.
  const Eigen::Vector2d c = sim.truth.apparent_limb_px.ellipse.centre;
  const double a = sim.truth.apparent_limb_px.ellipse.semi_major;
  const Eigen::Vector2d limb(c.x() + a, c.y());
  const double pixel_m = (*g.AuxFromPixel(limb + Eigen::Vector2d(1, 0)) - *g.AuxFromPixel(limb)).norm();
  o.band_half_width_m = 4 * pixel_m;
  const Segmentation narrow = SegmentDiskAndSpace(sim.image, sim.metadata, g, body, o);
  EXPECT_EQ(narrow.summary.region, "full frame");
  EXPECT_NE(narrow.summary.region_note.find("edge of the"), std::string::npos) << narrow.summary.region_note;
  o.band_half_width_m = 30 * pixel_m;  // the limb 10 px off lies well inside
  const Segmentation wide = SegmentDiskAndSpace(sim.image, sim.metadata, g, body, o);
  EXPECT_EQ(wide.summary.region, "limb band");
  EXPECT_NEAR(wide.summary.band_half_width_px, 30.0, 1.5);  // the pixel size changes a little along the limb
  // Both label the limb's pixels alike: a pixel 3 px outside and inside the true limb.
  for (const Segmentation* s : {&narrow, &wide}) {
    EXPECT_EQ(s->Label(static_cast<int>(c.x() + a + 3), static_cast<int>(c.y())), kSpacePixel);
    EXPECT_EQ(s->Label(static_cast<int>(c.x() + a - 3), static_cast<int>(c.y())), kDiskPixel);
  }
}

}  // namespace
}  // namespace limbus
