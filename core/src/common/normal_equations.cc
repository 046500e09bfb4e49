#include "limbus/common/normal_equations.h"

#include <stdexcept>

#include "kernels/kernels.h"
#include "limbus/simd.h"

namespace limbus {

void NormalEquations(const double* jacobian, const double* residuals, std::size_t rows, int cols, double* jtj,
                     double* jtr) {
  if (cols < 1 || cols > 8) throw std::invalid_argument("NormalEquations: cols must be 1 to 8");
  kernels::NormalEquations(ActiveSimdLevel(), jacobian, residuals, rows, cols, jtj, jtr);
}

}  // namespace limbus
