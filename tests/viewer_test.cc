// The QA viewer: the scene's geometry checked as numbers (no display needed),
// with no display needed; the screenshot itself is tested through the CLI.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <set>
#include <vtkProperty.h>

#include <vtkPropCollection.h>
#include <vtkAxis.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkPlot.h>
#include <vtkTable.h>

#include "disk_scene.h"
#include "viewer.h"
#include "limbus/conventions.h"

namespace limbus::app {
namespace {

DiskSceneInput KnownInput() {
  DiskSceneInput in;
  in.image = cv::Mat(400, 500, CV_16U, cv::Scalar(1000));
  cv::circle(in.image, cv::Point(250, 200), 150, cv::Scalar(40000), -1);
  in.fitted_px = {{252.0, 198.5}, 150.2, 149.1, RadFromDeg(10.0)};
  in.reference_px = {{250.0, 200.0}, 150.0, 149.0, 0.0};
  const std::vector<std::pair<std::string, int>> counts = {{"kept", 50}, {"segmentation", 4}, {"radius16", 3}, {"circle17", 2}, {"fourier18", 1}};
  for (const auto& [flag, n] : counts)
    for (int i = 0; i < n; ++i) in.points.push_back({in.fitted_px.PointAt(0.1 * i), flag, 10.0 * i});
  in.text_lines = {"test"};
  return in;
}

TEST(DiskScene, EllipsePolylinesSitAtTheReportCoordinates) {
  const DiskSceneInput in = KnownInput();
  const DiskScene s = BuildDiskScene(in);
  ASSERT_EQ(s.fitted_ellipse->GetNumberOfPoints(), 720);
  for (vtkIdType i = 0; i < 720; i += 37) {
    double p[3];
    s.fitted_ellipse->GetPoint(i, p);
    const Eigen::Vector2d expected = in.fitted_px.PointAt(2 * kPi * static_cast<double>(i) / 720);
    // VTK stores points as float: 2.4e-4 px of resolution at a 3712 px image's far side.
    EXPECT_NEAR(p[0], expected.x(), 1e-4);
    EXPECT_NEAR(p[1], -expected.y(), 1e-4);  // line n is drawn at y = -n
  }
  // The reference ellipse is dashed: every other run of 6 segments is left out.
  EXPECT_EQ(s.reference_ellipse->GetNumberOfLines(), 360);
  EXPECT_EQ(s.fitted_ellipse->GetNumberOfLines(), 720);
}

TEST(DiskScene, EachFlagHasItsPointsColourAndLegendEntry) {
  const DiskScene s = BuildDiskScene(KnownInput());
  EXPECT_EQ(s.points.at("kept")->GetNumberOfPoints(), 50);
  EXPECT_EQ(s.points.at("segmentation")->GetNumberOfPoints(), 4);
  EXPECT_EQ(s.points.at("radius16")->GetNumberOfPoints(), 3);
  EXPECT_EQ(s.points.at("circle17")->GetNumberOfPoints(), 2);
  EXPECT_EQ(s.points.at("fourier18")->GetNumberOfPoints(), 1);
  // Colours are distinct per layer.
  std::set<std::tuple<double, double, double>> colours;
  for (const auto& style : PointLayerStyles()) {
    double rgb[3];
    s.layer_actors.at(style.flag)->GetProperty()->GetColor(rgb);
    colours.insert({rgb[0], rgb[1], rgb[2]});
  }
  EXPECT_EQ(colours.size(), PointLayerStyles().size());
  ASSERT_EQ(s.legend_entries.size(), 3 + PointLayerStyles().size());
  EXPECT_EQ(s.legend_entries[0], "fitted ellipse");
  EXPECT_NE(s.legend_entries[3].find("(50)"), std::string::npos);
  // The correction vector is magnified to a tenth of the radius: 15 px from a 2.5 px shift.
  EXPECT_NEAR(s.correction_magnification, 15.0 / std::hypot(2.0, 1.5), 1e-9);
}

TEST(DiskScene, InsetsSitOnTheLimbAndAtTheWorstPoint) {
  const DiskSceneInput in = KnownInput();
  const DiskScene s = BuildDiskScene(in);
  ASSERT_EQ(s.insets.size(), 5u);
  // Top of the display is the smallest line; right the largest column.
  EXPECT_NEAR(s.insets[0].centre_px.y(), in.fitted_px.centre.y() - 149.1, 0.5);
  EXPECT_NEAR(s.insets[1].centre_px.x(), in.fitted_px.centre.x() + 150.2, 0.5);
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(in.fitted_px.Implicit(s.insets[i].centre_px), 0.0, 1e-9);
  // The worst kept point has the largest |residual|: kept point 49, 490 m.
  EXPECT_NE(s.insets[4].label.find("490 m"), std::string::npos) << s.insets[4].label;
}

TEST(ResidualChart, OneSeriesPerRuleWithPointsAndTheKeptRangeFixed) {
  const DiskSceneInput in = KnownInput();
  const vtkSmartPointer<vtkRenderer> r = ResidualChartRenderer(in, ViewOptions{});
  auto* actor = vtkContextActor::SafeDownCast(r->GetViewProps()->GetLastProp());
  ASSERT_NE(actor, nullptr);
  auto* chart = vtkChartXY::SafeDownCast(actor->GetScene()->GetItem(0));
  ASSERT_NE(chart, nullptr);
  EXPECT_EQ(chart->GetNumberOfPlots(), 5);  // every rule has points in this input
  EXPECT_EQ(chart->GetPlot(0)->GetInput()->GetNumberOfRows(), 50);
  // +-6 RMS of the kept residuals (0, 10, ..., 490 m): RMS 284.5 m.
  double rms = 0;
  for (int i = 0; i < 50; ++i) rms += 100.0 * i * i;
  rms = std::sqrt(rms / 50);
  EXPECT_NEAR(chart->GetAxis(vtkAxis::LEFT)->GetMaximum(), 6 * rms, 1e-9);
}

TEST(DiskScene, WindowLevelComesFromTheHistogram) {
  cv::Mat im(100, 100, CV_16U, cv::Scalar(1000));
  im(cv::Rect(0, 0, 50, 100)).setTo(30000);
  const auto [window, level] = WindowLevelFromHistogram(im);
  EXPECT_DOUBLE_EQ(window, 29000.0);
  EXPECT_DOUBLE_EQ(level, 15500.0);
}

}  // namespace
}  // namespace limbus::app
