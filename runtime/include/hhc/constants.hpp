// The runtime's one copy of pi and of the degree-radian conversion (module hhc_base, header only).
// Every runtime module uses these instead of a literal or M_PI: the values are the literal's
// double, so an expression written with them is bit-identical to the same expression with M_PI.
#pragma once

namespace hhc {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;  // radians per degree: x_deg * kDeg is x in radians

}  // namespace hhc
