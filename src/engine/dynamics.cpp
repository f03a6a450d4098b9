#include "dynamics.hpp"

#include <limits>

namespace ftc {

bool Dynamics::solve_mimic(Data &data, const Vec &q, const Vec &v,
                           const Vec &t, Vec &a) const {
  const int n = nv();
  pinocchio::crba(*model, data, CRef(q), pinocchio::Convention::LOCAL);
  data.M.triangularView<Eigen::StrictlyLower>() =
      data.M.transpose().triangularView<Eigen::StrictlyLower>();
  const Mat &M = data.M;
  const Vec b = t - pinocchio::nonLinearEffects(*model, data, q, v);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n == 2) {
    const double m00 = M(0, 0), m01 = M(0, 1), m10 = M(1, 0), m11 = M(1, 1);
    const double det = m00 * m11 - m01 * m10;
    if (!(m00 > 0.0 && det > 0.0)) {
      a.setConstant(nan);
      return false;
    }
    a[0] = (m11 * b[0] - m01 * b[1]) / det;
    a[1] = (m00 * b[1] - m10 * b[0]) / det;
    return true;
  }
  if (n == 1) {
    if (!(M(0, 0) > 0.0)) {
      a.setConstant(nan);
      return false;
    }
    a = b / M(0, 0);
    return true;
  }
  Eigen::LLT<Mat> llt(M);
  if (llt.info() != Eigen::Success) {
    a.setConstant(nan);
    return false;
  }
  a = llt.solve(b);
  return true;
}

}  // namespace ftc
