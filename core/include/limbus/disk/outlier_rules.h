// limbus/disk/outlier_rules.h -- SPEC 1.6: outlier rejection (16)-(18), on
// edge points already moved to the auxiliary plane (metres).
//
// Each rule flags kept points only, so a point carries the first rule that
// rejected it. (16) is a hard admissible range; (17) and (18) are 3-sigma
// tests, about the median with sigma = 1.4826 MAD (limbus's) or, as in the
// paper, about the mean with the standard deviation.
#pragma once

#include <vector>

#include "limbus/disk/limb_edge_points.h"

namespace limbus {

// (16): flags kept points whose radius |(X, Y)| is outside [r_lo_m, r_hi_m].
void RejectByRadius16(std::vector<EdgePointRecord>& points, double r_lo_m, double r_hi_m);
// (17), as limbus runs it: at each point a local quadratic n(t) of its
// neighbours within r_o_m along the limb, in the frame of the circle about
// (0, 0) through the point, fitted first with the limb's curvature held, then
// free on the neighbours 3 robust sigmas off the first; 3 robust sigmas
// (1.4826 MAD) on its slope (less the lean that the pointing and the ellipse
// give a clean limb's normal) and its curvature about their medians, with a
// local scale where a texture widens it. `per_point_sigma`: each point's
// features over their sigma from its own fit; on a half-lit visible disk it
// keeps the crescent's ends, whose edges pull pitch, so the pipeline asks for
// it in infrared bands only. On the SEVIRI-like infrared sample 1.0 % of the
// points within 3 sigma of the true limb fall out, and none beyond 5 sigma
// stays (the paper's local circle: 2.8 %).
void RejectByLocalShape17(std::vector<EdgePointRecord>& points, double r_o_m, bool per_point_sigma = false);
// (17) as the paper gives it: a local circle through the neighbours within
// r_o_m, 3 standard deviations about the mean on the direction cosine G and
// the local radius R (statistics the outliers themselves inflate).
void RejectByLocalCircle17(std::vector<EdgePointRecord>& points, double r_o_m);
// (18): residuals from an L-term Fourier series of r(phi); 3-sigma, repeated
// up to `passes` times while it rejects anything.
void RejectByFourier18(std::vector<EdgePointRecord>& points, int terms, int passes, bool robust = true);

}  // namespace limbus
