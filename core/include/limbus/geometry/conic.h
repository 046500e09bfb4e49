// limbus/geometry/conic.h -- conics and ellipses in a plane (SPEC 1.7).
//
// A conic A x^2 + B xy + C y^2 + D x + E y + F = 0, its ellipse parameters
// (centre, semi-axes, tilt of the major axis from +x toward +y) and back.
// The paper writes (19) with A = 1; here the coefficients are kept general
// and scaled to unit norm. FitConicAlgebraic is the total-least-squares
// algebraic fit on Hartley-normalised points: exact for points on a conic.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace limbus {

struct Conic {
  Eigen::Matrix<double, 6, 1> coefficients = Eigen::Matrix<double, 6, 1>::Zero();  // A B C D E F
  double Evaluate(const Eigen::Vector2d& p) const;
  bool IsEllipse() const;  // B^2 - 4AC < 0 and a real curve
};

struct Ellipse {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double semi_major = 0.0;
  double semi_minor = 0.0;
  double tilt_rad = 0.0;  // major axis from +x toward +y, in (-pi/2, pi/2]

  Conic ToConic() const;
  Eigen::Vector2d PointAt(double parameter_rad) const;
  // Algebraic distance normalised to the ellipse: (u/a)^2 + (v/b)^2 - 1.
  double Implicit(const Eigen::Vector2d& p) const;
};

// nullopt when the conic is not a real ellipse (hyperbola, parabola, empty).
std::optional<Ellipse> EllipseFromConic(const Conic& conic);

// The ellipse with every point's y multiplied by y_scale > 0 (x unchanged):
// a stretch of the lines alone, as a scan function's r_y scale does (SPEC
// 1.8). Centre, axes and tilt all follow; nullopt only for a degenerate input.
std::optional<Ellipse> ScaledAlongY(const Ellipse& e, double y_scale);

// Total-least-squares algebraic fit; needs at least 5 points. nullopt when
// degenerate (fewer points, collinear, non-finite input).
std::optional<Conic> FitConicAlgebraic(const std::vector<Eigen::Vector2d>& points);

// First-order (Sampson) distance of p from the ellipse, in p's unit:
// F / |grad F| with F = (u/a)^2 + (v/b)^2 - 1 in the ellipse's axes; > 0 outside.
double SampsonDistance(const Ellipse& e, const Eigen::Vector2d& p);
// The same for many points (the ellipse's trigonometry once): out[i] =
// scale * SampsonDistance(e, points[i]).
void SampsonDistances(const Ellipse& e, const std::vector<Eigen::Vector2d>& points, double* out, double scale = 1.0);
// The same with each distance's gradient with respect to the ellipse's
// (centre x, centre y, semi-major, semi-minor, tilt), exactly (the chain rule
// through F and |grad F|): gradient[5 i + k] = scale * d out_i / d param_k.
void SampsonDistancesAndGradients(const Ellipse& e, const std::vector<Eigen::Vector2d>& points, double* out,
                                  double* gradient, double scale = 1.0);

// Points moved to their centroid and scaled so that their mean distance from
// it is `mean_distance` (q = scale (p - mean)): the conditioning every conic
// fit runs in (Hartley's uses sqrt 2).
struct NormalisedPoints {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double scale = 1.0;
  std::vector<Eigen::Vector2d> points;
};
// nullopt for no points, a non-finite point or all points equal.
std::optional<NormalisedPoints> NormalisePoints(const std::vector<Eigen::Vector2d>& points, double mean_distance);
// A conic's coefficients in normalised coordinates -> the conic in the original ones (unit norm).
Conic DenormaliseConic(const Eigen::Matrix<double, 6, 1>& coefficients, const NormalisedPoints& normalisation);

}  // namespace limbus
