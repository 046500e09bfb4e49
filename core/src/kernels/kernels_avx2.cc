// The kernels on AVX2 (lanes4.h's one register): this file alone is compiled
// with -mavx2 (and no FMA, core/CMakeLists.txt), and run only where the
// processor has AVX2 (kernels.cc).
#define LIMBUS_KERNELS_FOR_AVX2 1
#include "kernels/kernels_body.h"
