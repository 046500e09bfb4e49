// The QA viewer: the scene's geometry checked as numbers (no display needed),
// with no display needed; the screenshot itself is tested through the CLI.
#include "viewer/viewer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <unistd.h>
#include <vtkAxis.h>
#include <vtkCellData.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkDataArray.h>
#include <vtkMapper.h>
#include <vtkPlot.h>
#include <vtkPropCollection.h>
#include <vtkProperty.h>
#include <vtkTable.h>

#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/landmark_files.h"
#include "limbus/jobs/disk_job.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"
#include "test_util.h"
#include "viewer/disk_scene.h"
#include "viewer/layout.h"
#include "viewer/overlays.h"
#include "viewer/plugins.h"
#include "viewer/render.h"
#include "viewer/series.h"
#include "viewer/target_scene.h"

namespace limbus::app {
namespace {

DiskSceneInput KnownInput() {
  DiskSceneInput in;
  in.image = cv::Mat(400, 500, CV_16U, cv::Scalar(1000));
  cv::circle(in.image, cv::Point(250, 200), 150, cv::Scalar(40000), -1);
  in.fitted_px = {{252.0, 198.5}, 150.2, 149.1, RadFromDeg(10.0)};
  in.reference_px = {{250.0, 200.0}, 150.0, 149.0, 0.0};
  const std::vector<std::pair<std::string, int>> counts = {
      {"kept", 50}, {"segmentation", 4}, {"radius16", 3}, {"circle17", 2}, {"fourier18", 1}};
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
  EXPECT_EQ(s.legend_entries[0], "estimated limb (the corrections, priors included)");
  EXPECT_NE(s.legend_entries[3].find("(50)"), std::string::npos);
  // The correction vector is magnified to a tenth of the radius: 15 px from a 2.5 px shift.
  EXPECT_NEAR(s.correction_magnification, 15.0 / std::hypot(2.0, 1.5), 1e-9);
}

// The landmark chips: accepted and other coasts in their own layers, and
// each accepted chip's shift as a segment 20 times its length from its centre.
TEST(DiskScene, ChipsDrawTheirCoastsAndTheAcceptedOnesMagnifiedShifts) {
  DiskSceneInput in = KnownInput();
  SceneChip a;
  a.coast_px = {{100, 100}, {101, 100}, {102, 100}};
  a.centre_px = {101, 100};
  a.shift_px = {0.25, -0.5};
  a.accepted = true;
  SceneChip b = a;
  b.accepted = false;
  b.centre_px = {300, 300};
  in.chips = {a, b, a};
  const DiskScene s = BuildDiskScene(in);
  const auto lines = [&](const std::string& layer) {
    return vtkPolyData::SafeDownCast(s.layer_actors.at(layer)->GetMapper()->GetInput());
  };
  EXPECT_EQ(lines("coasts_accepted")->GetNumberOfLines(), 2);
  EXPECT_EQ(lines("coasts_rejected")->GetNumberOfLines(), 1);
  vtkPolyData* shifts = lines("chip_shifts");
  ASSERT_EQ(shifts->GetNumberOfLines(), 2);
  double p0[3], p1[3];
  shifts->GetPoint(0, p0);
  shifts->GetPoint(1, p1);
  EXPECT_NEAR(p1[0] - p0[0], 20.0 * 0.25, 1e-4);
  EXPECT_NEAR(p1[1] - p0[1], -20.0 * -0.5, 1e-4);  // line n is drawn at y = -n
  EXPECT_NE(s.legend_entries.back().find("chip shift x20"), std::string::npos);
}

TEST(DiskScene, InsetsSitOnKeptPointsAndAtTheWorstPoint) {
  const DiskSceneInput in = KnownInput();
  const DiskScene s = BuildDiskScene(in);
  ASSERT_EQ(s.insets.size(), 5u);
  // Four kept points (on the fitted ellipse), labelled by position angle.
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(in.fitted_px.Implicit(s.insets[i].centre_px), 0.0, 1e-6);
    EXPECT_EQ(s.insets[i].label.rfind("PA ", 0), 0u) << s.insets[i].label;
  }
  // The worst kept point has the largest |residual|: kept point 49, 490 m.
  EXPECT_NE(s.insets[4].label.find("490 m"), std::string::npos) << s.insets[4].label;
}

// The insets go where the limb is: on a 60-deg arc at the bottom of the
// disk, all four lie on it and spread along it (a quarter of it apart), none
// at the top or the sides where a partial disk has no limb.
TEST(ViewLayout, InsetsSpreadAlongTheArcThePointsCover) {
  const Eigen::Vector2d centre(1000.0, -500.0);
  std::vector<Eigen::Vector2d> arc;  // position angles -120 to -60 deg (below the centre as drawn)
  for (int i = 0; i <= 600; ++i) {
    const double pa = RadFromDeg(-120.0 + 0.1 * i);
    arc.push_back(centre + 1400.0 * Eigen::Vector2d(std::cos(pa), -std::sin(pa)));
  }
  const auto spots = SpreadInsets(arc, centre, 4);
  ASSERT_EQ(spots.size(), 4u);
  const double expected[4] = {-112.5, -97.5, -82.5, -67.5};  // the middles of the arc's quarters
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d d = spots[static_cast<size_t>(i)].centre_px - centre;
    EXPECT_NEAR(DegFromRad(std::atan2(-d.y(), d.x())), expected[i], 0.2);
    char label[32];
    std::snprintf(label, sizeof label, "PA %.0f deg", expected[i]);
    EXPECT_EQ(spots[static_cast<size_t>(i)].label.substr(0, 4), std::string(label).substr(0, 4));
  }
  // An arc across +-180 deg (the left limb) is one arc, not two ends.
  std::vector<Eigen::Vector2d> left;
  for (int i = 0; i <= 400; ++i) {
    const double pa = RadFromDeg(160.0 + 0.1 * i);
    left.push_back(centre + 1400.0 * Eigen::Vector2d(std::cos(pa), -std::sin(pa)));
  }
  for (const auto& spot : SpreadInsets(left, centre, 4)) EXPECT_LT(spot.centre_px.x(), centre.x() - 1300.0);
  EXPECT_TRUE(SpreadInsets({}, centre, 4).empty());
}

// Issue 12: a square full disk, a 10:1 strip (the Himawari segment) and a 4:1
// band (the Meteosat segments), each at the sizes analysts use: the image
// keeps its aspect ratio, nothing overlaps it or another panel, all inside.
TEST(ViewLayout, NoPanelOverlapsTheImageForAnyShape) {
  struct Case {
    int w, h, cols, rows;
  };
  const Case cases[] = {{1024, 1024, 3712, 3712}, {1600, 600, 2750, 275}, {1600, 600, 3712, 928},
                        {1024, 1024, 2750, 275},  {800, 1200, 3712, 928}, {640, 480, 600, 600}};
  for (const Case& c : cases) {
    const ViewLayout l = LayoutDiskView(c.w, c.h, c.cols, c.rows, 5);
    const PixelRect* image = l.Find("image");
    ASSERT_NE(image, nullptr);
    const std::string at = std::to_string(c.w) + "x" + std::to_string(c.h) + " for " + std::to_string(c.cols) + "x" +
                           std::to_string(c.rows);
    // Aspect within one pixel of rounding.
    EXPECT_NEAR(image->width() * static_cast<double>(c.rows) / c.cols, image->height(), 1.0) << at;
    for (const auto& v : l.viewports) {
      EXPECT_GE(v.rect.x0, 0) << at << " " << v.name;
      EXPECT_GE(v.rect.y0, 0) << at << " " << v.name;
      EXPECT_LE(v.rect.x1, c.w) << at << " " << v.name;
      EXPECT_LE(v.rect.y1, c.h) << at << " " << v.name;
      EXPECT_GT(v.rect.width(), 0) << at << " " << v.name;
      for (const auto& o : l.viewports) {
        if (&o == &v) continue;
        EXPECT_FALSE(v.rect.Intersects(o.rect)) << at << ": " << v.name << " and " << o.name;
      }
    }
    for (const char* name : {"text", "legend", "chart", "inset0", "inset4"}) EXPECT_NE(l.Find(name), nullptr) << name;
  }
  // VTK's viewport is y up: the top-left quarter is (0, 0.5)-(0.5, 1).
  const auto vp = PixelRect{0, 0, 50, 50}.VtkViewport(100, 100);
  EXPECT_EQ(vp, (std::array<double, 4>{0.0, 0.5, 0.5, 1.0}));
}

// Issue 12's day at a glance: 24 simulated images an hour apart with the
// pitch drifting 2"/h; the series reads their reports back in time order and
// its weighted mean of pitch is the same-weighted mean of the truths within
// three of its sigmas.
TEST(Series, TwentyFourSimulatedReportsGiveTheTruthsWeightedMean) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_series_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<double> truth_pitch, unix_s;
  for (int hour = 23; hour >= 0; --hour) {  // written out of order on purpose
    DiskScenario sc = test::SmallScenario();
    sc.nominal.width_px = sc.nominal.height_px = 464;
    sc.nominal.sensor =
        std::make_shared<CgmsGeosSensor>(CgmsParameters{231.5, 231.5, -13642337.0 / 8, -13642337.0 / 8, Sweep::kY});
    sc.nominal.utc = UtcTime::FromUnixSeconds(1718150400.0 + 3600.0 * hour);  // 2024-06-12T00:00Z + hours
    sc.truth.attitude_error.pitch_rad = RadFromArcsec(-20.0 + 2.0 * hour);
    sc.seed = static_cast<std::uint64_t>(100 + hour);
    const SimulatedDisk sim = SimulateDisk(sc);
    const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
    char name[32];
    std::snprintf(name, sizeof name, "r%02d.json", 23 - hour);
    std::ofstream(dir / name) << DiskReportToJson(r, sim.metadata, DiskPipelineOptions{}, "sim.png");
    truth_pitch.insert(truth_pitch.begin(), sim.truth.pitch_arcsec);
    unix_s.insert(unix_s.begin(), sim.metadata.utc.UnixSeconds());
  }
  const SeriesInput series = SeriesFromReports({dir.string()});
  ASSERT_EQ(series.points.size(), 24u);
  double sw = 0.0, swt = 0.0;
  for (std::size_t i = 0; i < 24; ++i) {
    EXPECT_NEAR(series.points[i].unix_s, unix_s[i], 1e-3) << i;
    ASSERT_EQ(series.points[i].status[0], "estimated") << i;
    const double w = 1.0 / (series.points[i].sigma[0] * series.points[i].sigma[0]);
    sw += w, swt += w * truth_pitch[i];
  }
  const SeriesMean m = WeightedMean(series, 0);
  EXPECT_EQ(m.n, 24);
  EXPECT_NEAR(m.mean, swt / sw, 3.0 * m.sigma) << "sigma " << m.sigma;
  // The drift shows as a spread far above the mean's sigma: 2"/h over 24 h is 13.8" RMS.
  EXPECT_GT(m.spread, 10.0);
  const auto lines = SeriesTextLines(series);
  EXPECT_NE(lines[1].find("pitch (arcsec): weighted mean"), std::string::npos) << lines[1];
}

TEST(ViewLayout, LongLinesWrapAtSpacesAndTheTextFitsItsPanel) {
  const std::vector<std::string> lines = {"short",
                                          std::string(30, 'x') + " " + std::string(10, 'y') + " tail words here"};
  const auto wrapped = WrapLines(lines, 20);
  for (const auto& w : wrapped) EXPECT_LE(w.size(), 20u) << w;
  EXPECT_EQ(wrapped.front(), "short");
  std::string joined;
  for (const auto& w : wrapped) joined += w;
  for (const char* word : {"yyyyyyyyyy", "tail", "words", "here"}) EXPECT_NE(joined.find(word), std::string::npos);
  std::vector<std::string> many(20, "a line of the report that says something about the fit");
  std::vector<std::string> out;
  const PixelRect panel{0, 0, 400, 300};
  const int font = FitTextToRect(many, panel, 20, &out);
  EXPECT_LT(font, 20);
  EXPECT_LE(1.2 * font * static_cast<double>(out.size()), panel.height());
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

// Plugins: the example (a good plugin), an ABI mismatch, a missing entry
// point, a file that is not a library, and a plugin whose overlay fails.
TEST(Plugins, LoaderAcceptsTheGoodAndReportsEachRejection) {
  const PluginRegistry r = PluginRegistry::Load({EXAMPLE_PLUGIN_DIR, TEST_PLUGIN_DIR});
  std::set<std::string> names;
  for (const auto& p : r.loaded()) names.insert(p.descriptor->name);
  EXPECT_EQ(names, (std::set<std::string>{"limbus.builtin", "example", "test"}));
  std::map<std::string, std::string> reasons;
  for (const auto& rej : r.rejected()) reasons[std::filesystem::path(rej.path).filename().string()] = rej.reason;
  ASSERT_EQ(reasons.size(), 3u);
  EXPECT_NE(reasons["limbus_test_abi_mismatch.so"].find("ABI version mismatch: expected 1, found 2"), std::string::npos)
      << reasons["limbus_test_abi_mismatch.so"];
  EXPECT_NE(reasons["limbus_test_missing_symbol.so"].find("missing symbol limbus_plugin_entry"), std::string::npos)
      << reasons["limbus_test_missing_symbol.so"];
  EXPECT_NE(reasons["not_a_library.so"].find("cannot load"), std::string::npos) << reasons["not_a_library.so"];
  for (const auto& rej : r.rejected())
    if (rej.path.find("abi_mismatch") != std::string::npos) {
      EXPECT_EQ(rej.found_abi, 2);
    }
  // Loading the same directory twice loads each plugin once.
  const PluginRegistry twice = PluginRegistry::Load({EXAMPLE_PLUGIN_DIR, EXAMPLE_PLUGIN_DIR});
  EXPECT_EQ(twice.loaded().size(), 2u);
  EXPECT_TRUE(twice.rejected().empty());
}

TEST(Plugins, OverlaysDrawIntoTheSceneAndFailuresAreReported) {
  const PluginRegistry r = PluginRegistry::Load({EXAMPLE_PLUGIN_DIR, TEST_PLUGIN_DIR});
  const DiskSceneInput in = KnownInput();
  const auto results = RunOverlays(in, r,
                                   {"test.cross", "test.fail", "example.limb-ticks", "example.quadrant-rms",
                                    "limbus.residual-whiskers", "limbus.limb-coverage"});
  ASSERT_EQ(results.size(), 6u);
  // test.cross: two polylines and three points at the fitted centre.
  EXPECT_EQ(results[0].polylines, 2);
  EXPECT_EQ(results[0].points, 3);
  ASSERT_TRUE(results[0].geometry);
  EXPECT_EQ(results[0].geometry->GetNumberOfPoints(), 7);
  double p[3];
  results[0].geometry->GetPoint(0, p);
  EXPECT_NEAR(p[0], in.fitted_px.centre.x() - 10, 1e-4);
  EXPECT_NEAR(p[1], -in.fitted_px.centre.y(), 1e-4);
  EXPECT_EQ(results[0].text, std::vector<std::string>{"test: cross drawn"});
  // test.fail: its message, nothing drawn.
  EXPECT_EQ(results[1].error, "deliberate failure for the test");
  EXPECT_FALSE(results[1].actor);
  // The example: 12 ticks; 4 quadrant lines.
  EXPECT_EQ(results[2].polylines, 12);
  EXPECT_EQ(results[3].text.size(), 4u);
  // Built in: one whisker per kept point (50), and the coverage line.
  EXPECT_EQ(results[4].polylines, 50);
  ASSERT_EQ(results[5].text.size(), 1u);
  EXPECT_NE(results[5].text[0].find("coverage: kept points in"), std::string::npos);

  DiskScene scene = BuildDiskScene(in);
  AddOverlaysToScene(scene, results);
  EXPECT_TRUE(scene.overlay_actors.count("test.cross"));
  EXPECT_TRUE(scene.overlay_actors.count("example.limb-ticks"));
  EXPECT_FALSE(scene.overlay_actors.count("test.fail"));
  EXPECT_TRUE(scene.renderer->GetActors()->IsItemPresent(scene.overlay_actors.at("test.cross")));
  const std::string text = scene.text->GetInput();
  EXPECT_NE(text.find("test.fail failed: deliberate failure for the test"), std::string::npos) << text;
  EXPECT_NE(text.find("example: east quadrant"), std::string::npos) << text;

  EXPECT_THROW(RunOverlays(in, r, {"no.such-overlay"}), InputError);
}

// The target scene: one ray line per exposure carrying its residual, markers
// at each estimate in local east-north-up metres, the ellipsoid's axes equal
// to the covariance's.
TEST(TargetScene, RaysMarkersAndEllipsoidSitWhereTheReportPutsThem) {
  const BodyEllipsoid wgs84 = BodyEllipsoid::Wgs84();
  const Eigen::Vector3d target = wgs84.EcefFromGeodetic({RadFromDeg(30.5), RadFromDeg(50.0), 0.0});
  const Eigen::Vector3d up = wgs84.Normal(target).normalized();  // geodetic up, as the scene's frame
  const Eigen::Vector3d east_axis = Eigen::Vector3d::UnitZ().cross(up).normalized();
  const Eigen::Vector3d north = up.cross(east_axis);
  TargetSceneInput in;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d cam = target + 670e3 * up + (i - 5.5) * 60e3 * north;
    in.camera_positions_m.push_back(cam);
    in.directions.push_back((cam - target).normalized());
    in.whitened_residuals.push_back(0.25 * i);
  }
  const Eigen::Vector3d east = east_axis;
  in.estimates_m["optimal"] = target + 3.0 * east;
  in.estimates_m["collinearity"] = target + 3.0 * east + 4.0 * north;
  in.truth_m = target;
  const Eigen::Vector3d sigma(4.0, 9.0, 16.0);  // east, north, up
  Eigen::Matrix3d basis;
  basis << east, north, up;
  in.covariance_m2 = basis * sigma.cwiseProduct(sigma).asDiagonal() * basis.transpose();

  const TargetScene s = BuildTargetScene(in);
  ASSERT_EQ(s.rays->GetNumberOfLines(), 12);
  ASSERT_EQ(s.near_rays->GetNumberOfLines(), 12);
  ASSERT_EQ(s.track->GetNumberOfPoints(), 12);
  vtkDataArray* res = s.rays->GetCellData()->GetScalars();
  for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(res->GetTuple1(i), 0.25 * i);
  // Origin at the optimal estimate: the truth is 3 m west of it, collinearity
  // 4 m north (to 1e-5 m: the scene's frame is the one 3 m east, whose up
  // differs by 5e-7 rad).
  EXPECT_LT((s.marker_enu_m.at("optimal")).norm(), 1e-9);
  EXPECT_LT((s.marker_enu_m.at("truth") - Eigen::Vector3d(-3, 0, 0)).norm(), 1e-5);
  EXPECT_LT((s.marker_enu_m.at("collinearity") - Eigen::Vector3d(0, 4, 0)).norm(), 1e-5);
  // Camera 0 in the overview, in km: 330 km south, 670 km up (a straight line in ENU).
  double p[3];
  s.track->GetPoint(0, p);
  EXPECT_NEAR(p[0], -0.003, 1e-3);  // the origin is 3 m east of the target
  EXPECT_NEAR(p[1], -330.0, 1e-3);
  EXPECT_NEAR(p[2], 670.0, 1e-3);
  // The ellipsoid: extents along east, north, up are the sigmas.
  double bounds[6];
  s.ellipsoid->GetBounds(bounds);
  // The tessellated sphere (32 x 16: no vertex on the equator) falls short
  // across by 1 - cos(pi / 30) = 0.55 % (measured 0.548 %); up is exact.
  EXPECT_NEAR(bounds[1] - bounds[0], 2 * sigma.x(), 0.012 * sigma.x());
  EXPECT_NEAR(bounds[3] - bounds[2], 2 * sigma.y(), 0.012 * sigma.y());
  EXPECT_NEAR(bounds[5] - bounds[4], 2 * sigma.z(), 0.012 * sigma.z());
  EXPECT_EQ(s.legend_entries,
            (std::vector<std::string>{"collinearity", "optimal", "truth", "optimal 1-sigma ellipsoid"}));
  TargetSceneInput empty;
  EXPECT_THROW(BuildTargetScene(empty), InputError);
}

// The view of a result in memory names the format and files read (issue 40:
// it said "PNG/TIFF" for every input).
TEST(DiskScene, AResultInMemoryNamesTheFormatItWasReadFrom) {
  const ImageInput in = ReadImageInput({test::RealFile(test::kB11)});
  DiskPipelineOptions o;
  o.estimate = SizeParameter::kLimbHeight;
  const DiskReport r = RunDiskPipeline(in.image, *in.metadata, o);
  const DiskSceneInput scene = SceneInputFromReport(r, o, in.image, in.files.front(), &in);
  bool named = false;
  for (const auto& line : scene.text_lines) named |= line == "source: JMA HRIT B11, " + test::kB11;
  EXPECT_TRUE(named) << scene.text_lines.front();
  const DiskSceneInput plain = SceneInputFromReport(r, o, in.image, in.files.front());
  for (const auto& line : plain.text_lines) EXPECT_EQ(line.find("source: JMA"), std::string::npos);
}

// Issue 40: a SEVIRI image (north down, east left as stored) is drawn half a
// turn round, north up, and says so; position angles are as drawn.
TEST(DiskScene, ASeviriImageIsDrawnNorthUpAndItsAnglesAsDrawn) {
  const ImageInput in = ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5)});
  DiskPipelineOptions o;
  o.estimate = SizeParameter::kLimbHeight;
  const DiskReport r = RunDiskPipeline(in.image, *in.metadata, o);
  const DiskSceneInput scene = SceneInputFromReport(r, o, in.image, in.files.front(), &in);
  EXPECT_TRUE(scene.half_turn);
  bool said = false;
  for (const auto& line : scene.text_lines) said |= line == "drawn north up: the stored image turned half a turn";
  EXPECT_TRUE(said);
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  EXPECT_FALSE(SceneInputFromReport(RunDiskPipeline(b11.image, *b11.metadata, o), o, b11.image, "b11", &b11).half_turn);
  // +column (stored) is drawn to the left, half a turn round: 180 deg; line 0 up is 90 deg as stored.
  EXPECT_NEAR(DegFromRad(DrawnPositionAngleRad({1.0, 0.0}, true)), 180.0, 1e-12);
  EXPECT_NEAR(DegFromRad(DrawnPositionAngleRad({0.0, -1.0}, false)), 90.0, 1e-12);
  EXPECT_NEAR(DegFromRad(DrawnPositionAngleRad({0.0, -1.0}, true)), -90.0, 1e-12);
}

}  // namespace
}  // namespace limbus::app

namespace limbus::app {
namespace {

// `limbus view REPORT.json` draws the chips the run drew (from the report's
// chips file): the same chips accepted, each coast through the report's
// corrected navigation where the run put it (the chip's centre moved by the
// landmark solution: on the masked Meteosat pair the fused estimate is the
// landmarks' to 1e-6"), and the same shifts (8 significant digits in the file).
TEST(DiskScene, AReportsChipsAreDrawnWhereTheRunDrewThem) {
  DiskJob job;
  job.files = {test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)};
  job.measure = Measure::kBoth;
  const DiskRun run = RunDiskJob(job);
  ASSERT_TRUE(run.failure.empty()) << run.failure;
  ASSERT_TRUE(run.landmarks.has_value());
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_view_chips_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string report = (dir / "r.json").string(), chips = (dir / "c.csv").string();
  std::ofstream(report) << DiskReportToJson(run.report, run.meta, run.options, run.input.files.front(), "", &run.input,
                                            &*run.landmarks, chips);
  std::ofstream(chips) << ChipsCsv(run.landmarks->chips);
  std::ifstream in(report);
  const DiskSceneInput back = SceneInputFromReportJson(nlohmann::json::parse(in), report);
  std::map<std::pair<double, double>, const LandmarkChip*> by_centre;
  int accepted = 0;
  for (const LandmarkChip& c : run.landmarks->chips) {
    by_centre[{c.centre_px.x(), c.centre_px.y()}] = &c;
    accepted += c.flag == ChipFlag::kAccepted ? 1 : 0;
  }
  int drawn_accepted = 0;
  double worst_place_px = 0.0, worst_shift_px = 0.0;
  for (const SceneChip& s : back.chips) {
    const LandmarkChip* c = nullptr;  // the run's chip at that centre (8 significant digits: within 1e-4 px)
    for (auto it = by_centre.lower_bound({s.centre_px.x() - 1e-3, -1e9}); it != by_centre.end(); ++it)
      if ((Eigen::Vector2d(it->first.first, it->first.second) - s.centre_px).norm() < 1e-3) c = it->second;
    ASSERT_NE(c, nullptr) << s.centre_px.transpose();
    EXPECT_EQ(s.accepted, c->flag == ChipFlag::kAccepted);
    if (!s.accepted) continue;
    ++drawn_accepted;
    const Eigen::Vector2d middle = 0.5 * (s.coast_px.front() + s.coast_px.back());
    worst_place_px = std::max(worst_place_px, (middle - (c->centre_px + c->predicted_shift_px)).norm());
    worst_shift_px = std::max(worst_shift_px, (s.shift_px - c->shift_px).norm());
  }
  std::printf("%d of %zu chips accepted; drawn %.2e px at most from the run's place, shifts within %.1e px\n",
              drawn_accepted, back.chips.size(), worst_place_px, worst_shift_px);
  EXPECT_EQ(drawn_accepted, accepted);
  EXPECT_GT(accepted, 10);
  EXPECT_EQ(back.geometric_fit_limb_px.size(), 720u);  // the limbs' curves come back from the report too
  EXPECT_LT(worst_place_px, 1e-3);
  EXPECT_LT(worst_shift_px, 1e-5);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace limbus::app

namespace limbus::app {
namespace {

// The signed distance (outward positive) of `p` from a closed curve drawn
// through `curve` (VTK's points of the drawn polyline, y = -line), px.
double SideOfDrawnCurve(vtkPolyData* curve, const Eigen::Vector2d& p, const Eigen::Vector2d& centre) {
  const vtkIdType n = curve->GetNumberOfPoints();
  double best = 1e300, side = 0.0;
  for (vtkIdType i = 0; i < n; ++i) {
    double a3[3], b3[3];
    curve->GetPoint(i, a3);
    curve->GetPoint((i + 1) % n, b3);
    const Eigen::Vector2d a(a3[0], -a3[1]), b(b3[0], -b3[1]);
    const Eigen::Vector2d t = (b - a).normalized();
    const double s = std::clamp((p - a).dot(t), 0.0, (b - a).norm());
    const double d = (p - (a + s * t)).norm();
    if (d >= best) continue;
    best = d;
    Eigen::Vector2d normal(t.y(), -t.x());
    if (normal.dot(a - centre) < 0.0) normal = -normal;
    side = (p - a).dot(normal);
  }
  return side;
}

// Issue 40: one story from the whiskers, the chart, the CSV and the picture.
// The residuals (whiskers, chart, points CSV) measure from the geometric fit;
// the view draws that fit's limb as its own curve, and at every kept point
// further than 0.05 px from it (its 720 chords' sag is 0.013 px at a 1366 px
// radius) the point lies on the side its residual's sign says. The ellipse
// fitted to that limb is up to 0.67 px off it on the Himawari segment: drawn
// instead, 572 of its 1311 kept points (44 %) lay on the wrong side.
TEST(DiskScene, EveryKeptPointLiesOnTheSideOfTheDrawnFitItsResidualSays) {
  const std::vector<std::vector<std::filesystem::path>> images = {
      {test::RealFile(test::kB11)},
      {test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)}};
  for (const auto& files : images) {
    DiskJob job;
    job.files = files;
    job.measure = Measure::kLimb;
    const DiskRun run = RunDiskJob(job);
    ASSERT_TRUE(run.failure.empty()) << run.failure;
    const DiskSceneInput in =
        SceneInputFromReport(run.report, run.options, run.input.image, "t", &run.input, nullptr, &run.meta);
    ASSERT_TRUE(in.geometric_fit_px.has_value());
    ASSERT_EQ(in.geometric_fit_limb_px.size(), 720u);
    const DiskScene s = BuildDiskScene(in);
    ASSERT_TRUE(s.geometric_fit_curve);
    ASSERT_EQ(s.geometric_fit_curve->GetNumberOfPoints(), 720);
    int kept = 0, judged = 0, wrong = 0;
    for (const ScenePoint& p : in.points) {
      if (p.flag != "kept") continue;
      ++kept;
      const double side = SideOfDrawnCurve(s.geometric_fit_curve, p.pixel, in.geometric_fit_px->centre);
      if (std::abs(side) <= 0.05) continue;
      ++judged;
      wrong += (side > 0.0) != (p.residual_m > 0.0) ? 1 : 0;
    }
    std::printf("%s: %d kept points, %d further than 0.05 px from the drawn fit, %d on the wrong side\n",
                run.input.format.c_str(), kept, judged, wrong);
    EXPECT_GT(judged, kept / 2);  // not a vacuous test: most points are judged
    EXPECT_EQ(wrong, 0);
  }
}

}  // namespace
}  // namespace limbus::app
