// limbus/disk/corrections.h -- SPEC 1.8: corrections (22)-(24), control
// points and the geo-referencing polynomial.
//
// Corrections mean "add this to the nominal value to get the true one", the
// same meaning as the simulator's truth. The paper's (24), pitch = atan(Xc /
// D), ignores that the limb cone is seen obliquely: a cone of half-angle theta
// tilted by alpha cuts the plane through the Earth's centre in an ellipse
// centred at D sin 2alpha / (cos 2theta + cos 2alpha), 1 / cos^2 theta = 1.023
// times D tan alpha at GEO. limbus inverts that exactly (and reports the
// paper's value beside it). Likewise the altitude: the limb's auxiliary-plane
// semi-axes are a(D) / |S.P0(D)| times the nominal distance to the plane;
// limbus solves for D instead of scaling by 0.5 (a/a_d + b/b_d).
// Signs (conventions.h): positive pitch moves the Earth west (Xc < 0), positive
// roll moves it south (Yc < 0), positive yaw tilts the ellipse by +yaw.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "limbus/geometry/conic.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/reference_ellipse.h"

namespace limbus {

struct Corrections {
  double pitch_arcsec = 0.0, roll_arcsec = 0.0, yaw_arcsec = 0.0, altitude_m = 0.0, scale_epsilon = 1.0;
  // The paper's (24) and scale factor, for comparison.
  double pitch_paper_arcsec = 0.0, roll_paper_arcsec = 0.0, altitude_paper_m = 0.0;
  double centre_shift_px = 0.0;  // |fitted - reference| image centres
};

// (24) and the altitude and scale corrections from the fitted auxiliary-plane
// ellipse (metres), exact for the oblique limb cone. `tilt_fixed`: the fit held
// the tilt, so the yaw is not measured (0). Epsilon multiplies the scan
// function's r_y (SPEC 1.8): it is taken as the y-stretch that gives the limb the
// reference's axis ratio, and the rest from the limb with that stretch undone
// (the paper's altitude and epsilon mix the two). `apparent_body` is the body the
// limb belongs to (raised by the limb height), as `reference` was computed for.
Corrections ComputeCorrections(const Ellipse& fitted_aux_m, bool tilt_fixed, const Eigen::Vector3d& satellite_in_ecef_m,
                               const ReferenceEllipse& reference, const BodyEllipsoid& apparent_body);

// (22): a point of the fitted ellipse moved to its twin on the reference
// ellipse: the fitted centre and tilt undone, each axis rescaled. The tilt's
// cosine and sine once for all the points.
class TwinOnReference {
 public:
  TwinOnReference(const Ellipse& fitted_aux_m, const ReferenceEllipse& reference);
  Eigen::Vector2d operator()(const Eigen::Vector2d& point_aux_m) const;

 private:
  Ellipse fitted_;
  double reference_a_m_, reference_b_m_, cos_tilt_, sin_tilt_;
};

// Observed pixel -> reference pixel as a polynomial of total degree `degree`
// in the normalised pixel ((m, n) - origin) / scale.
struct GeoreferencingPolynomial {
  bool fitted = false;  // false: no control points (a masked edge, fewer points than unknowns)
  int degree = 1;
  int rank = 0, unknowns = 0;    // points on one conic leave degree >= 2 rank-deficient
  Eigen::MatrixXd coefficients;  // unknowns x 2 (column, line), monomials of normalised (m, n)
  Eigen::Vector2d origin_px = Eigen::Vector2d::Zero();
  double scale_px = 1.0;
  double rms_px = 0.0, max_px = 0.0;
  std::vector<std::pair<int, int>> exponents;  // (i, j) of m^i n^j per row
  Eigen::Vector2d Apply(const Eigen::Vector2d& pixel) const;
};

// Least squares (minimum norm where rank-deficient) over the control points
// from_px[i] -> to_px[i]; origin the points' mean, scale their largest
// coordinate offset from it.
GeoreferencingPolynomial FitGeoreferencingPolynomial(const std::vector<Eigen::Vector2d>& from_px,
                                                     const std::vector<Eigen::Vector2d>& to_px, int degree);

}  // namespace limbus
