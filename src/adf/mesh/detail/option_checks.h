#pragma once

/// @file option_checks.h
/// @brief The option checks contourAdf() and simplifyOnAdf() share, and numbers as their
/// messages print them.

#include <adf/core/error.h>
#include <adf/pack/packed_adf.h>

#include <cmath>
#include <sstream>
#include <string>

namespace adf::detail {

/// @p x as people read it (1.5, not 1.500000).
inline std::string numberText(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

/// @throw InputError, prefixed by @p where, unless @p tolerance (world units) is finite and at
/// least @p adf's absolute bound: only then can the ADF's queries certify anything about the
/// field it was built from.
inline void checkTolerance(const Adf& adf, double tolerance, const std::string& where) {
    if (!(std::isfinite(tolerance) && tolerance >= adf.bound.absolute))
        throw InputError(where + ": the tolerance must be at least the ADF's bound " +
                         numberText(adf.bound.absolute) + " (world units), got " +
                         numberText(tolerance));
}

} // namespace adf::detail
