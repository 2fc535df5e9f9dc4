#include "estimators/solvers/p3p.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "estimators/solvers/polynomial.h"

namespace noisevo {

bool PoseFromThreePoints(const Eigen::Vector3d points[3], const Eigen::Vector3d camera_points[3],
                         Rigid3* pose) {
  const Eigen::Vector3d x12 = points[0] - points[1], x13 = points[0] - points[2];
  const Eigen::Vector3d c12 = camera_points[0] - camera_points[1], c13 = camera_points[0] - camera_points[2];
  Eigen::Matrix3d X, C;
  X << x12, x13, x12.cross(x13);
  C << c12, c13, c12.cross(c13);
  const double det = X.determinant();
  if (!(std::abs(det) > 1e-12 * std::pow(x12.norm() * x13.norm(), 2))) return false;
  const Eigen::Matrix3d R = C * X.inverse();
  if (!R.allFinite()) return false;
  // With noisy lambdas R is not exactly orthonormal; the quaternion of the matrix is normalised.
  const Eigen::Quaterniond q(R);
  *pose = Rigid3(q, Eigen::Vector3d(camera_points[0] - q.normalized() * points[0]));
  return pose->translation.allFinite();
}

int SelectByFourthPoint(const Rigid3* candidates, int n, const Eigen::Vector3d& point,
                        const Eigen::Vector3d& bearing) {
  int best = -1;
  double best_error = INFINITY;
  const double bx = bearing.x() / bearing.z(), by = bearing.y() / bearing.z();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c = candidates[i] * point;
    if (!(c.z() > 0)) continue;
    const double ex = c.x() / c.z() - bx, ey = c.y() / c.z() - by;
    const double error = ex * ex + ey * ey;
    if (error < best_error) {
      best_error = error;
      best = i;
    }
  }
  return best;
}

namespace {

// Polynomials by increasing degree, small and fixed in size.
template <int N, int M>
void MultiplyAdd(const double (&a)[N], const double (&b)[M], double sign, double* out) {
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < M; ++j) out[i + j] += sign * a[i] * b[j];
}

bool Finite3(const Eigen::Vector3d v[3]) { return v[0].allFinite() && v[1].allFinite() && v[2].allFinite(); }

}  // namespace

int SolveP3PGao(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings_in[3], Rigid3 solutions[4]) {
  if (!Finite3(points) || !Finite3(bearings_in)) return 0;
  Eigen::Vector3d y[3];
  for (int i = 0; i < 3; ++i) y[i] = bearings_in[i].normalized();
  // A = point 0, B = point 1, C = point 2.
  const double ab2 = (points[0] - points[1]).squaredNorm();
  const double bc2 = (points[1] - points[2]).squaredNorm();
  const double ac2 = (points[0] - points[2]).squaredNorm();
  if (!(ab2 > 0 && bc2 > 0 && ac2 > 0)) return 0;
  const double p = 2.0 * y[1].dot(y[2]);
  const double q = 2.0 * y[0].dot(y[2]);
  const double r = 2.0 * y[0].dot(y[1]);
  const double a = bc2 / ab2, b = ac2 / ab2;
  // Conic 1: A1 y^2 + B1(x) y + C1(x); conic 2: A2 y^2 + B2(x) y + C2(x) (coefficients by increasing power of
  // x). A1 = 1 - a, A2 = -b are constants. P = A1 C2 - A2 C1, Q = A1 B2 - A2 B1, S = B1 C2 - B2 C1; the
  // resultant in y is P^2 - Q S, of degree 4 in x.
  const double A1 = 1.0 - a;
  const double P[3] = {A1 + b, -A1 * q, A1 * (1.0 - b) - a * b};
  const double Q[2] = {-b * p, b * r};
  const double S[4] = {-p, p * q + a * r - b * r, -p * (1.0 - b) - a * r * q, a * r};
  double res[5] = {0, 0, 0, 0, 0};
  MultiplyAdd(P, P, 1.0, res);
  MultiplyAdd(Q, S, -1.0, res);
  double xs[4];
  const int nx = SolveQuartic(res[4], res[3], res[2], res[1], res[0], xs);
  int n = 0;
  for (int i = 0; i < nx; ++i) {
    const double x = xs[i];
    if (!(x > 0)) continue;
    // A2 * conic1 - A1 * conic2 = -Q(x) y - P(x) = 0.
    const double qx = Q[0] + Q[1] * x;
    if (std::abs(qx) < 1e-14) continue;
    const double yy = -(P[0] + P[1] * x + P[2] * x * x) / qx;
    if (!(yy > 0)) continue;
    const double v = x * x + yy * yy - x * yy * r;
    if (!(v > 0)) continue;
    const double pc = std::sqrt(ab2 / v);
    const Eigen::Vector3d camera_points[3] = {x * pc * y[0], yy * pc * y[1], pc * y[2]};
    if (PoseFromThreePoints(points, camera_points, &solutions[n])) ++n;
  }
  return n;
}

int SolveP3PLambdaTwist(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings_in[3],
                        Rigid3 solutions[4]) {
  if (!Finite3(points) || !Finite3(bearings_in)) return 0;
  Eigen::Vector3d y[3];
  for (int i = 0; i < 3; ++i) y[i] = bearings_in[i].normalized();
  const double b12 = -2.0 * y[0].dot(y[1]), b13 = -2.0 * y[0].dot(y[2]), b23 = -2.0 * y[1].dot(y[2]);
  const double a12 = (points[0] - points[1]).squaredNorm();
  const double a13 = (points[0] - points[2]).squaredNorm();
  const double a23 = (points[1] - points[2]).squaredNorm();
  if (!(a12 > 0 && a13 > 0 && a23 > 0)) return 0;
  // l^T M_ij l = a_ij with M12 = [1 b12/2 0; b12/2 1 0; 0 0 0] etc. D1 = a23 M12 - a12 M23, D2 = a23 M13 -
  // a13 M23.
  Eigen::Matrix3d D1, D2;
  D1 << a23, 0.5 * b12 * a23, 0, 0.5 * b12 * a23, a23 - a12, -0.5 * b23 * a12, 0, -0.5 * b23 * a12, -a12;
  D2 << a23, 0, 0.5 * b13 * a23, 0, -a13, -0.5 * b23 * a13, 0.5 * b13 * a23, -0.5 * b23 * a13, a23 - a13;
  // det(D1 + g D2) = det D2 g^3 + tr(adj(D2) D1) g^2 + tr(adj(D1) D2) g + det D1.
  auto adjugate = [](const Eigen::Matrix3d& M) {
    Eigen::Matrix3d A;
    A.row(0) = M.row(1).cross(M.row(2));
    A.row(1) = M.row(2).cross(M.row(0));
    A.row(2) = M.row(0).cross(M.row(1));
    return Eigen::Matrix3d(A.transpose());  // adj(M) = cofactor(M)^T, the cofactor rows being crosses of rows
  };
  const Eigen::Matrix3d ad1 = adjugate(D1), ad2 = adjugate(D2);
  double gammas[3];
  const int ng =
      SolveCubic(D2.determinant(), (ad2 * D1).trace(), (ad1 * D2).trace(), D1.determinant(), gammas);
  if (ng == 0) return 0;
  // Any real root factors D0; the largest in magnitude is the best conditioned in practice.
  double g = gammas[0];
  for (int i = 1; i < ng; ++i)
    if (std::abs(gammas[i]) > std::abs(g)) g = gammas[i];
  const Eigen::Matrix3d D0 = D1 + g * D2;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(D0);
  const Eigen::Vector3d sigma = eig.eigenvalues();
  const Eigen::Matrix3d E = eig.eigenvectors();
  // The eigenvalue of smallest magnitude is the null direction; the other two must have opposite signs.
  int null_index = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(sigma(i)) < std::abs(sigma(null_index))) null_index = i;
  const int i_a = (null_index + 1) % 3, i_b = (null_index + 2) % 3;
  const int i_pos = sigma(i_a) > sigma(i_b) ? i_a : i_b, i_neg = i_pos == i_a ? i_b : i_a;
  if (!(sigma(i_pos) > 0 && sigma(i_neg) < 0)) return 0;
  const double s = std::sqrt(-sigma(i_neg) / sigma(i_pos));
  int n = 0;
  for (double sign : {1.0, -1.0}) {
    // The line (e_pos - sign s e_neg) . l = 0, solved for l1: l1 = w0 l2 + w1 l3.
    const Eigen::Vector3d c = E.col(i_pos) - sign * s * E.col(i_neg);
    if (!(std::abs(c(0)) > 1e-12 * c.norm())) continue;
    const double w0 = -c(1) / c(0), w1 = -c(2) / c(0);
    // l = l3 (w0 tau + w1, tau, 1): the conic D2 gives a quadratic in tau = l2 / l3.
    const Eigen::Vector3d u(w0, 1, 0), k(w1, 0, 1);
    double taus[2];
    const int nt = SolveQuadratic(u.dot(D2 * u), 2.0 * u.dot(D2 * k), k.dot(D2 * k), taus);
    for (int t = 0; t < nt; ++t) {
      const double tau = taus[t];
      if (!(tau > 0)) continue;
      const double den = tau * tau + b23 * tau + 1.0;
      if (!(den > 0)) continue;
      Eigen::Vector3d l;
      l(2) = std::sqrt(a23 / den);
      l(1) = tau * l(2);
      l(0) = w0 * l(1) + w1 * l(2);
      if (!(l(0) > 0)) continue;
      // Gauss-Newton on the three original equations.
      for (int it = 0; it < 5; ++it) {
        const Eigen::Vector3d F(l(0) * l(0) + l(1) * l(1) + b12 * l(0) * l(1) - a12,
                                l(0) * l(0) + l(2) * l(2) + b13 * l(0) * l(2) - a13,
                                l(1) * l(1) + l(2) * l(2) + b23 * l(1) * l(2) - a23);
        if (F.cwiseAbs().maxCoeff() < 1e-15 * (a12 + a13 + a23)) break;
        Eigen::Matrix3d J;
        J << 2 * l(0) + b12 * l(1), 2 * l(1) + b12 * l(0), 0,  //
            2 * l(0) + b13 * l(2), 0, 2 * l(2) + b13 * l(0),   //
            0, 2 * l(1) + b23 * l(2), 2 * l(2) + b23 * l(1);
        const double det = J.determinant();
        if (!(std::abs(det) > 1e-300)) break;
        l -= J.inverse() * F;
      }
      if (!(l.minCoeff() > 0) || !l.allFinite()) continue;
      const Eigen::Vector3d camera_points[3] = {l(0) * y[0], l(1) * y[1], l(2) * y[2]};
      if (n < 4 && PoseFromThreePoints(points, camera_points, &solutions[n])) ++n;
    }
  }
  return n;
}

}  // namespace noisevo
