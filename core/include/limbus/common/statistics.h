// limbus/common/statistics.h -- the sample statistics the methods share.
//
// Median is the element of rank n/2 of the sorted sample (for an even n the
// upper of the two middle values, so it is always a sample value); an empty
// sample has no median and gives NaN, which callers test or pass on.
// RobustCentreAndScale gives the median and 1.4826 x the median absolute
// deviation: the centre and sigma of a Gaussian sample's clean part, which
// outliers cannot inflate (the 3-sigma tests of rules (17) and (18)).
#pragma once

#include <vector>

namespace limbus {

// Rank-n/2 element; NaN for an empty sample.
double Median(std::vector<double> sample);

struct CentreAndScale {
  double centre = 0.0;
  double scale = 0.0;  // 1.4826 MAD (robust) or the standard deviation
};

// Median and 1.4826 MAD; an empty sample returns `fallback` unchanged.
CentreAndScale RobustCentreAndScale(std::vector<double> sample, const CentreAndScale& fallback);

// Mean and population standard deviation of the finite values; {0, 0} with
// none, sd 0 with one.
CentreAndScale MeanAndDeviationOfFinite(const std::vector<double>& sample);

}  // namespace limbus
