#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace hm {

/// The median of v (the upper one of an even count); 0 for none.
inline double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + long(m), v.end());
    return v[m];
}

/// A standard deviation robust to outliers: 1.4826 times the median absolute value of the
/// residuals r (the normal distribution's sigma from its median absolute deviation about 0).
inline double robustSigma(std::vector<double> r)
{
    for (double &x : r)
        x = std::abs(x);
    return 1.4826 * median(std::move(r));
}

} // namespace hm
