// Kernel widths in the plant's own scale (issue 10): a relative width w_d is the kernel's standard
// deviation as a fraction of the range of state variable d, so that one number means the same on
// every plant. The variance (34) is sigma_d = (w_d (high_d - low_d))^2; Table 5's pendulum
// variances (0.2, 50) over [-pi, pi] x [-15 pi, 15 pi] are w = (0.071, 0.075).
#pragma once

#include "lspi/types.hpp"

namespace lspi {

// sigma_d = (w_d (high_d - low_d))^2. `width` has one entry (for every variable) or one per
// variable. Throws InvalidArgument for an empty, inverted or infinite box, or a width that is not
// positive and finite, or variances that overflow or underflow.
Vector relative_sigma(ConstVectorRef low, ConstVectorRef high, ConstVectorRef width);

}  // namespace lspi
