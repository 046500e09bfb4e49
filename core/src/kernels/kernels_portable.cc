// The kernels in plain C++ (lanes4.h's four doubles): every processor's, and
// the reference the vector levels are tested against.
#define LIMBUS_KERNELS_PORTABLE 1
#include "kernels/kernels_body.h"
