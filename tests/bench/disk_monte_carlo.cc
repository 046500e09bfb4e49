// Monte Carlo accuracy of the disk method (issue 4): simulated images with
// random true errors, the pipeline, every fit method and OpenCV's fits on the
// same kept points, against the truth, the paper's figures and the
// Kanatani-Cramer-Rao bound for the same point noise.
//
//   build/tests/bench/limbus_disk_monte_carlo --case a --images 100 [--threads 2] [--json out.json]
//   (the "estimate" row is the pipeline's own answer, the MAP estimate with priors, with its reported
//   1-sigma and the ratio of its RMS error to that sigma: 1 means the sigma is honest)
//   (--case may also name a scenario file: its own noise, with random true errors;
//   --min-coverage-deg sets the coverage below which the tilt is fixed, default 180;
//   --full-frame segments the whole frame instead of the limb band)
//
// Cases: a) SEVIRI-like infrared full disk, strong impulse and additive-
// multiplicative noise; b) visible, 80 % of the disk unlit; c) visible, 90 %
// unlit; d) infrared with a 10 km atmosphere limb height, not compensated
// (d) and compensated (d+); cap, band, quarter) the IR disk cropped like real
// HRIT segments; textured, textured-vis) the IR and the 80 % unlit visible disk
// over a textured Earth (resources/scenarios/seviri_*_textured_scenario.json). True errors: roll and pitch uniform in
// +-2 arcmin, yaw in +-0.1 deg, distance in +-10 km, epsilon in 1 +- 1.7e-4; the pipeline's
// yaw and epsilon priors are set to describe them.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/geometry/sun.h"
#include "limbus/simulation/disk_simulator.h"

using namespace limbus;

namespace {

struct Errors {
  std::vector<double> roll, pitch, centre_px, yaw, altitude_km, epsilon_ppm;  // epsilon - 1 in 1e-6
  // The estimate only: its reported 1-sigma per image, and how often each status came.
  std::vector<double> sigma_roll, sigma_pitch, sigma_yaw, sigma_altitude_km, sigma_epsilon_ppm;
  std::map<std::string, int> yaw_status, altitude_status, epsilon_status;
  int failures = 0;
  int fallbacks = 0;  // OpenCV: fitEllipseDirect/AMS returned fitEllipse's own answer
};

double Rms(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}
double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string UtcForLitShare(const ImageMetadata& meta, double target) {
  // The lit share seen from the satellite falls through the evening; search minutes after 18:00.
  const ImagingGeometry g = meta.Geometry();
  auto lit_share = [&](const UtcTime& t) {
    const Eigen::Vector3d sun = SunDirectionInEcef(t);
    long long hits = 0, lit = 0;
    for (int n = 0; n < meta.height_px; n += 16)
      for (int m = 0; m < meta.width_px; m += 16) {
        const auto x = g.GroundPointFromPixel(Eigen::Vector2d(m, n));
        if (!x) continue;
        ++hits;
        lit += g.body().Normal(*x).dot(sun) > 0;
      }
    return static_cast<double>(lit) / static_cast<double>(hits);
  };
  UtcTime t = UtcTime::Parse("2024-03-20T18:00:00Z");
  for (int minute = 0; minute < 300; ++minute) {
    UtcTime u = t;
    u.unix_seconds += 60LL * minute;
    if (lit_share(u) <= target) return u.ToIso8601();
  }
  return t.ToIso8601();
}

struct Case {
  std::string name, description;
  DiskScenario scenario;
  std::vector<double> limb_heights_m;  // one pipeline run per value
};

Case MakeCase(const std::string& id, const std::string& source_dir) {
  Case c;
  c.name = id;
  const std::string ir = source_dir + "/resources/scenarios/seviri_ir_scenario.json";
  const std::string vis = source_dir + "/resources/scenarios/seviri_vis_scenario.json";
  if (id == "a") {
    c.description = "SEVIRI-like IR full disk, 1 % impulses, 2 % additive, 5 % multiplicative noise";
    c.scenario = LoadDiskScenario(ir);
    c.limb_heights_m = {0.0};
  } else if (id == "b" || id == "c") {
    const double lit = id == "b" ? 0.2 : 0.1;
    c.scenario = LoadDiskScenario(vis);
    c.scenario.nominal.utc = UtcTime::Parse(UtcForLitShare(c.scenario.nominal, lit));
    c.description = std::string("SEVIRI-like visible, ") + (id == "b" ? "80" : "90") + " % unlit at " +
                    c.scenario.nominal.utc.ToIso8601();
    c.limb_heights_m = {0.0};
  } else if (id == "textured" || id == "textured-vis") {
    // The textured Earth (Blue Marble + 50 % fractal cloud; a new cloud field per image, from its seed).
    const bool vis_case = id == "textured-vis";
    c.scenario = LoadDiskScenario(source_dir + "/resources/scenarios/seviri_" + (vis_case ? "vis" : "ir") +
                                  "_textured_scenario.json");
    if (vis_case) c.scenario.nominal.utc = UtcTime::Parse(UtcForLitShare(c.scenario.nominal, 0.2));
    c.description = std::string("SEVIRI-like ") +
                    (vis_case ? "visible, 80 % unlit at " + c.scenario.nominal.utc.ToIso8601() : std::string("IR")) +
                    ", textured Earth (Blue Marble, 50 % fractal cloud, a new field per image)";
    c.limb_heights_m = {0.0};
  } else if (id == "d") {
    c.description = "SEVIRI-like IR, 10 km atmosphere limb height: d = not compensated, d+ = compensated";
    c.scenario = LoadDiskScenario(ir);
    c.scenario.scene.atmosphere_height_m = 10000.0;
    c.limb_heights_m = {0.0, 10000.0};
  } else if (id == "cap" || id == "band" || id == "quarter") {
    // Partial disks like real HRIT segments, cropped from the IR full disk (3712 x 3712, SEVIRI grid:
    // LFAC < 0, so the last lines are the north): a 1/10 polar cap (Himawari's segment 10 of 10), a 1/8
    // equatorial band with both limbs (two Meteosat segments), a quarter disk.
    c.scenario = LoadDiskScenario(ir);
    const int n = c.scenario.nominal.height_px;
    auto scan_aligned = [](int line) { return line - line % 3; };  // crops keep the 3-line scans whole
    if (id == "cap") c.scenario.crop = CropWindow{0, scan_aligned(n - n / 10), n, n - scan_aligned(n - n / 10)};
    if (id == "band") c.scenario.crop = CropWindow{0, scan_aligned(n / 2 - n / 16), n, n / 8};
    if (id == "quarter") c.scenario.crop = CropWindow{0, 0, n / 2, n / 2};
    c.description = "SEVIRI-like IR, cropped: " + id;
    c.limb_heights_m = {0.0};
  } else if (id.size() > 5 && id.substr(id.size() - 5) == ".json") {
    c.description = "scenario " + id;
    c.name = std::filesystem::path(id).stem().string();
    c.scenario = LoadDiskScenario(id);
    c.limb_heights_m = {c.scenario.scene.atmosphere_height_m};
  } else {
    std::fprintf(stderr,
                 "unknown case '%s' (a, b, c, d, cap, band, quarter, textured, textured-vis, or a scenario file)\n",
                 id.c_str());
    std::exit(2);
  }
  return c;
}

// Constrained (b = a / k, tilt 0) or full KCR bound of the corrections.
Eigen::Vector4d CorrectionsBound(const Ellipse& truth_e, const std::vector<Eigen::Vector2d>& pts, double sigma,
                                 bool constrained, double ratio, const Eigen::Vector3d& p0, const ReferenceEllipse& ref,
                                 const BodyEllipsoid& body) {
  Eigen::Matrix<double, 5, 5> fisher = EllipseCramerRaoBound(truth_e, pts, sigma).inverse();
  Eigen::Matrix<double, 5, 5> cov;
  if (constrained) {
    Eigen::Matrix<double, 5, 3> j = Eigen::Matrix<double, 5, 3>::Zero();
    j(0, 0) = 1;
    j(1, 1) = 1;
    j(2, 2) = 1;
    j(3, 2) = 1.0 / ratio;
    const Eigen::Matrix3d c3 = (j.transpose() * fisher * j).inverse();
    cov = j * c3 * j.transpose();
  } else {
    cov = fisher.inverse();
  }
  // Jacobian of (pitch, roll, yaw arcsec, altitude km) with respect to the ellipse parameters.
  auto corr = [&](const Eigen::Matrix<double, 5, 1>& x) {
    const Ellipse e{{x[0], x[1]}, x[2], x[3], x[4]};
    const Corrections c = ComputeCorrections(e, false, p0, ref, body);
    return Eigen::Vector4d(c.pitch_arcsec, c.roll_arcsec, c.yaw_arcsec, c.altitude_m / 1000.0);
  };
  Eigen::Matrix<double, 5, 1> x0;
  x0 << truth_e.centre.x(), truth_e.centre.y(), truth_e.semi_major, truth_e.semi_minor, truth_e.tilt_rad;
  Eigen::Matrix<double, 4, 5> jac;
  for (int k = 0; k < 5; ++k) {
    const double h = k == 4 ? 1e-6 : 10.0;
    Eigen::Matrix<double, 5, 1> xp = x0, xm = x0;
    xp[k] += h;
    xm[k] -= h;
    jac.col(k) = (corr(xp) - corr(xm)) / (2 * h);
  }
  const Eigen::Matrix4d out = jac * cov * jac.transpose();
  return out.diagonal().cwiseSqrt();
}

std::optional<Ellipse> OpenCvFit(const std::vector<Eigen::Vector2d>& pts, int which, const Eigen::Vector2d& origin,
                                 cv::RotatedRect* raw) {
  std::vector<cv::Point2f> p;
  p.reserve(pts.size());
  for (const auto& q : pts)
    p.emplace_back(static_cast<float>((q.x() - origin.x()) / 1000.0),
                   static_cast<float>((q.y() - origin.y()) / 1000.0));
  cv::RotatedRect r;
  try {
    r = which == 0 ? cv::fitEllipse(p) : which == 1 ? cv::fitEllipseDirect(p) : cv::fitEllipseAMS(p);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  *raw = r;
  double a = static_cast<double>(r.size.width) / 2.0, b = static_cast<double>(r.size.height) / 2.0,
         tilt = RadFromDeg(static_cast<double>(r.angle));
  if (b > a) std::swap(a, b), tilt += kPi / 2;
  tilt = std::remainder(tilt, kPi);
  if (!(a > 0) || !std::isfinite(a)) return std::nullopt;
  return Ellipse{
      {static_cast<double>(r.center.x) * 1000.0 + origin.x(), static_cast<double>(r.center.y) * 1000.0 + origin.y()},
      a * 1000.0,
      b * 1000.0,
      tilt};
}

}  // namespace

// The yaw's uniform draw's range, and epsilon's sigma (the pipeline's default
// prior), drawn uniform in +-sqrt(3) sigma as the simulator applies it: a
// stretch of the lines alone (SPEC 1.8).
constexpr double kYawRangeArcsec = 360.0, kEpsilonSigma = 1e-4;

int main(int argc, char** argv) {
  std::string case_id = "a", json_path;
  int images = 100, threads = 2;
  unsigned seed = 20241212;
  double min_coverage_deg = 180.0;
  bool full_frame = false, verbose = false;
  CLI::App cli{"Monte Carlo of the disk method's corrections and their sigmas against known truth"};
  cli.add_option("--case", case_id, "a, b, c, d, cap, band, quarter, textured, textured-vis or a SCENARIO.json");
  cli.add_option("--images", images, "images")->check(CLI::Range(1, 1000000));
  cli.add_option("--threads", threads, "threads")->check(CLI::Range(1, 1024));
  cli.add_option("--seed", seed, "first image's seed");
  cli.add_option("--json", json_path, "write the figures as JSON here");
  cli.add_option("--min-coverage-deg", min_coverage_deg, "fit option min_coverage_for_tilt, degrees")
      ->check(CLI::Range(0.0, 360.0));
  cli.add_flag("--full-frame", full_frame, "segment the full frame, not the limb band");
  cli.add_flag("--verbose", verbose, "per-image lines");
  CLI11_PARSE(cli, argc, argv);
  const Case c = MakeCase(case_id, LIMBUS_SOURCE_DIR);
  // Angular size of a pixel at the image centre, for the centre error in pixels.
  const ImagingGeometry g0 = c.scenario.nominal.Geometry();
  const Eigen::Vector2d mid(0.5 * c.scenario.nominal.width_px, 0.5 * c.scenario.nominal.height_px);
  const double px_arcsec =
      ArcsecFromRad(std::acos(g0.ViewDirectionInEcef(mid).dot(g0.ViewDirectionInEcef(mid + Eigen::Vector2d(1, 0)))));
  std::printf("case %s: %s; %d images\n", c.name.c_str(), c.description.c_str(), images);

  const std::vector<std::string> methods = {"estimate",
                                            "paper",
                                            "known-ratio",
                                            "halir-flusser",
                                            "geometric",
                                            "opencv-fitEllipse",
                                            "opencv-fitEllipseDirect",
                                            "opencv-fitEllipseAMS",
                                            "paper-edges+paper-fit"};
  std::map<std::string, std::map<std::string, Errors>> errors;  // run label -> method -> errors
  std::map<std::string, std::vector<Eigen::Vector4d>> bounds;
  std::map<std::string, std::vector<double>> point_sigma_px, kept_points;
  std::mutex mu;
  std::atomic<int> next_image{0}, done{0};

  auto worker = [&] {
    for (int k = next_image++; k < images; k = next_image++) {
      std::mt19937_64 rng(seed + 7919ULL * static_cast<unsigned>(k));
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      DiskScenario sc = c.scenario;
      sc.seed = seed + static_cast<unsigned>(k);
      sc.truth.attitude_error = {RadFromArcsec(120.0 * u(rng)), RadFromArcsec(120.0 * u(rng)),
                                 RadFromArcsec(kYawRangeArcsec * u(rng))};
      sc.truth.distance_error_m = 10000.0 * u(rng);
      sc.truth.scale_epsilon = 1.0 + std::sqrt(3.0) * kEpsilonSigma * u(rng);
      const SimulatedDisk sim = SimulateDisk(sc);
      const DiskTruth& t = sim.truth;
      for (double limb_height : c.limb_heights_m) {
        const std::string run = c.limb_heights_m.size() > 1 && limb_height > 0 ? c.name + "+" : c.name;
        DiskPipelineOptions o;
        // The priors of the yaw and epsilon describe the truths (3 sigma of the
        // yaw's uniform draw, 1 sigma of epsilon's): where the arc is too short to tell
        // them, their priors' sigmas go into the others' (a held value off the
        // truth moves a short arc's centre), and that is honest only if the priors are.
        o.apriori_yaw_rad = RadFromArcsec(3.0 * kYawRangeArcsec / std::sqrt(3.0));
        o.scale_epsilon_sigma = kEpsilonSigma;
        o.limb_height_m = limb_height;
        o.min_coverage_for_tilt_rad = RadFromDeg(min_coverage_deg);
        o.limb_band = !full_frame;
        std::map<std::string, std::optional<Corrections>> results;
        std::optional<DiskReport> report;
        try {
          report = RunDiskPipeline(sim.image, sim.metadata, o);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          for (const auto& m : methods) errors[run][m].failures++;
          std::fprintf(stderr, "image %d: %s\n", k, e.what());
          continue;
        }
        results["estimate"] = report->corrections;
        if (verbose)
          std::fprintf(stderr,
                       "image %d (seed %llu): estimate pitch %+.3f\" roll %+.3f\" altitude %+.3f km, %lld kept, "
                       "texture %.1f m in runs of %.0f, profile %.1f m%s%s\n",
                       k, static_cast<unsigned long long>(sc.seed), report->corrections.pitch_arcsec - t.pitch_arcsec,
                       report->corrections.roll_arcsec - t.roll_arcsec,
                       (report->corrections.altitude_m - t.altitude_m) / 1000.0, report->counts[PointFlag::kKept],
                       report->estimate.edge_texture_sigma_m, report->estimate.edge_texture_run_points,
                       report->estimate.edge_profile_sigma_m, report->segmentation.region_note.empty() ? "" : "; ",
                       report->segmentation.region_note.c_str());
        const std::vector<Eigen::Vector2d> kept = report->KeptAux();
        const ImagingGeometry g = sim.metadata.Geometry();
        const Eigen::Vector3d p0 = g.satellite().position_in_ecef_m;
        const BodyEllipsoid apparent(g.body().equatorial_radius_m() + limb_height,
                                     g.body().polar_radius_m() + limb_height);
        const ReferenceEllipse& ref = report->reference;
        EllipseFitOptions fo;
        fo.known_axis_ratio = ref.AxisRatio();
        fo.min_coverage_for_tilt_rad = o.min_coverage_for_tilt_rad;
        bool constrained = false;
        for (FitMethod m : AllFitMethods()) {
          const EllipseFit f = FitEllipse(kept, m, fo);
          if (m == FitMethod::kGeometric) constrained = f.tilt_fixed;
          if (f.ok) results[ToString(m)] = ComputeCorrections(f.ellipse, f.tilt_fixed, p0, ref, apparent);
        }
        const Eigen::Vector2d origin = kept.front();
        cv::RotatedRect raw[3];
        for (int w = 0; w < 3; ++w) {
          const auto e = OpenCvFit(kept, w, origin, &raw[w]);
          if (e) results[methods[4 + static_cast<size_t>(w)]] = ComputeCorrections(*e, false, p0, ref, apparent);
        }
        auto same = [](const cv::RotatedRect& a, const cv::RotatedRect& b) {
          return a.center == b.center && a.size == b.size && a.angle == b.angle;
        };
        // The paper end to end: its edge points and its conic fit.
        DiskPipelineOptions po = o;
        po.edge_mode = EdgeMode::kPaper;
        po.fit_method = FitMethod::kPaperConic;
        try {
          const DiskReport pr = RunDiskPipeline(sim.image, sim.metadata, po);
          results[methods.back()] = pr.corrections;
        } catch (const std::exception&) {
        }
        // Point noise about the true (apparent) limb, and the bound for it.
        double s = 0, s2 = 0;
        for (const auto& p : kept) {
          const double d = SampsonDistance(t.apparent_limb_aux_m.ellipse, p);
          s += d, s2 += d * d;
        }
        const double n = static_cast<double>(kept.size());
        const double sigma = std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
        const Eigen::Vector4d bound = CorrectionsBound(t.apparent_limb_aux_m.ellipse, kept, sigma, constrained,
                                                       ref.AxisRatio(), p0, ref, apparent);
        const double pixel_m = (*g.AuxFromPixel(report->reference_image_px.PointAt(0) + Eigen::Vector2d(1, 0)) -
                                *g.AuxFromPixel(report->reference_image_px.PointAt(0)))
                                   .norm();
        std::lock_guard<std::mutex> lock(mu);
        bounds[run].push_back(bound);
        point_sigma_px[run].push_back(sigma / pixel_m);
        kept_points[run].push_back(n);
        if (same(raw[1], raw[0])) errors[run]["opencv-fitEllipseDirect"].fallbacks++;
        if (same(raw[2], raw[0])) errors[run]["opencv-fitEllipseAMS"].fallbacks++;
        for (const auto& m : methods) {
          Errors& e = errors[run][m];
          const auto it = results.find(m);
          if (it == results.end() || !it->second) {
            e.failures++;
            continue;
          }
          const Corrections& r = *it->second;
          if (m == "estimate") {
            const CorrectionEstimate& est = report->estimate;
            e.sigma_pitch.push_back(est.sigma[0]);
            e.sigma_roll.push_back(est.sigma[1]);
            e.sigma_yaw.push_back(est.sigma[2]);
            e.sigma_altitude_km.push_back(est.sigma[3] / 1000.0);
            e.sigma_epsilon_ppm.push_back(est.sigma[4] * 1e6);
            e.yaw_status[ToString(est.status[2])]++;
            e.altitude_status[ToString(est.status[3])]++;
            e.epsilon_status[ToString(est.status[4])]++;
          }
          e.roll.push_back(r.roll_arcsec - t.roll_arcsec);
          e.pitch.push_back(r.pitch_arcsec - t.pitch_arcsec);
          e.centre_px.push_back(std::hypot(r.roll_arcsec - t.roll_arcsec, r.pitch_arcsec - t.pitch_arcsec) / px_arcsec);
          e.yaw.push_back(r.yaw_arcsec - t.yaw_arcsec);
          e.altitude_km.push_back((r.altitude_m - t.altitude_m) / 1000.0);
          e.epsilon_ppm.push_back((r.scale_epsilon - t.scale_epsilon) * 1e6);
        }
      }
      const int d = ++done;
      if (d % 10 == 0 || d == images) std::fprintf(stderr, "  %d / %d images\n", d, images);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (auto& th : pool) th.join();

  nlohmann::ordered_json out;
  out["case"] = c.name;
  out["description"] = c.description;
  out["images"] = images;
  out["paper"] = {{"roll_pitch_arcsec", 3.0}, {"centre_px", 0.5}, {"yaw_arcsec", 200.0}, {"altitude_km", 1.5}};
  for (auto& [run, by_method] : errors) {
    std::vector<double> bp, br, by, ba;
    for (const auto& b : bounds[run]) bp.push_back(b[0]), br.push_back(b[1]), by.push_back(b[2]), ba.push_back(b[3]);
    std::printf("\nrun %s  (kept points %.0f on average, point noise %.3f px RMS about the true limb)\n", run.c_str(),
                Mean(kept_points[run]), Rms(point_sigma_px[run]));
    std::printf("%-26s %9s %9s %9s %9s %9s %9s %9s %9s %6s\n", "method", "roll\"", "pitch\"", "centre px", "yaw\"",
                "alt km", "eps 1e-6", "bias r\"", "bias p\"", "fail");
    nlohmann::ordered_json rj;
    for (const auto& m : methods) {
      const Errors& e = by_method[m];
      std::printf("%-26s %9.3f %9.3f %9.4f %9.1f %9.3f %9.1f %9.3f %9.3f %6d", m.c_str(), Rms(e.roll), Rms(e.pitch),
                  Rms(e.centre_px), Rms(e.yaw), Rms(e.altitude_km), Rms(e.epsilon_ppm), Mean(e.roll), Mean(e.pitch),
                  e.failures);
      if (e.fallbacks) std::printf("  (returned fitEllipse's answer %d times)", e.fallbacks);
      std::printf("\n");
      rj[m] = {{"roll_rms_arcsec", Rms(e.roll)},
               {"pitch_rms_arcsec", Rms(e.pitch)},
               {"centre_rms_px", Rms(e.centre_px)},
               {"yaw_rms_arcsec", Rms(e.yaw)},
               {"altitude_rms_km", Rms(e.altitude_km)},
               {"epsilon_rms", Rms(e.epsilon_ppm) * 1e-6},
               {"roll_bias_arcsec", Mean(e.roll)},
               {"pitch_bias_arcsec", Mean(e.pitch)},
               {"altitude_bias_km", Mean(e.altitude_km)},
               {"failures", e.failures},
               {"opencv_fallbacks_to_fitEllipse", e.fallbacks}};
    }
    {
      // The estimate's honesty: RMS error over RMS reported sigma, per parameter (1 is honest).
      const Errors& e = by_method["estimate"];
      auto ratio = [](const std::vector<double>& err, const std::vector<double>& sig) { return Rms(err) / Rms(sig); };
      std::printf("%-26s %9.3f %9.3f %9s %9.1f %9.3f %9.1f   (RMS of the reported 1-sigma)\n", "estimate sigma",
                  Rms(e.sigma_roll), Rms(e.sigma_pitch), "", Rms(e.sigma_yaw), Rms(e.sigma_altitude_km),
                  Rms(e.sigma_epsilon_ppm));
      std::printf("%-26s %9.2f %9.2f %9s %9.2f %9.2f %9.2f   (RMS error / RMS sigma)\n", "estimate error/sigma",
                  ratio(e.roll, e.sigma_roll), ratio(e.pitch, e.sigma_pitch), "", ratio(e.yaw, e.sigma_yaw),
                  ratio(e.altitude_km, e.sigma_altitude_km), ratio(e.epsilon_ppm, e.sigma_epsilon_ppm));
      std::printf("%-26s %9.4f px  (mean roll and pitch error over the pixel's %.2f\")\n", "estimate centre bias",
                  std::hypot(Mean(e.roll), Mean(e.pitch)) / px_arcsec, px_arcsec);
      rj["estimate_centre_bias_px"] = std::hypot(Mean(e.roll), Mean(e.pitch)) / px_arcsec;
      std::string statuses;
      for (const auto& [name, count] : e.yaw_status) statuses += " yaw " + name + " " + std::to_string(count);
      for (const auto& [name, count] : e.altitude_status)
        statuses += ", altitude " + name + " " + std::to_string(count);
      for (const auto& [name, count] : e.epsilon_status) statuses += ", epsilon " + name + " " + std::to_string(count);
      std::printf("%-26s%s\n", "estimate status:", statuses.c_str());
      rj["estimate_sigma"] = {{"roll_arcsec", Rms(e.sigma_roll)},
                              {"pitch_arcsec", Rms(e.sigma_pitch)},
                              {"yaw_arcsec", Rms(e.sigma_yaw)},
                              {"altitude_km", Rms(e.sigma_altitude_km)},
                              {"epsilon", Rms(e.sigma_epsilon_ppm) * 1e-6}};
      rj["estimate_error_over_sigma"] = {{"roll", ratio(e.roll, e.sigma_roll)},
                                         {"pitch", ratio(e.pitch, e.sigma_pitch)},
                                         {"yaw", ratio(e.yaw, e.sigma_yaw)},
                                         {"altitude", ratio(e.altitude_km, e.sigma_altitude_km)},
                                         {"epsilon", ratio(e.epsilon_ppm, e.sigma_epsilon_ppm)}};
      rj["estimate_status"] = {{"yaw", e.yaw_status}, {"altitude", e.altitude_status}, {"epsilon", e.epsilon_status}};
    }
    std::printf("%-26s %9.3f %9.3f %9.4f %9.1f %9.3f\n", "Cramer-Rao bound (geom.)", Rms(br), Rms(bp),
                std::hypot(Rms(br), Rms(bp)) / px_arcsec, Rms(by), Rms(ba));
    std::printf("%-26s %9.1f %9.1f %9.1f %9.0f %9.1f\n", "paper (80 % unlit)", 3.0, 3.0, 0.5, 200.0, 1.5);
    rj["cramer_rao"] = {
        {"roll_arcsec", Rms(br)}, {"pitch_arcsec", Rms(bp)}, {"yaw_arcsec", Rms(by)}, {"altitude_km", Rms(ba)}};
    rj["point_noise_px"] = Rms(point_sigma_px[run]);
    out["runs"][run] = rj;
  }
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}
