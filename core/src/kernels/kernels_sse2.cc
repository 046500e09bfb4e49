// The kernels on SSE2, x86-64's baseline (lanes4.h's two registers); compiled
// nowhere else (core/CMakeLists.txt).
#define LIMBUS_KERNELS_FOR_SSE2 1
#include "kernels/kernels_body.h"
