// Real roots of polynomials of degree 2, 3 and 4, for the minimal solvers.
//
// Closed forms (the stable quadratic formula; Cardano / the trigonometric form for cubics; Ferrari's
// resolvent cubic for quartics), each root then polished by Newton steps on the original polynomial, which
// removes most of the cancellation error of the closed forms. Coefficients are given from the highest degree
// down. A leading coefficient of exactly zero drops to the lower degree. Roots are returned in no particular
// order.
#pragma once

namespace noisevo {

// a x^2 + b x + c = 0. Returns the number of real roots (0, 1 or 2).
int SolveQuadratic(double a, double b, double c, double roots[2]);
// a x^3 + b x^2 + c x + d = 0. Returns the number of real roots (1 to 3, or fewer if a = 0).
int SolveCubic(double a, double b, double c, double d, double roots[3]);
// a x^4 + b x^3 + c x^2 + d x + e = 0. Returns the number of real roots (0 to 4).
int SolveQuartic(double a, double b, double c, double d, double e, double roots[4]);

}  // namespace noisevo
