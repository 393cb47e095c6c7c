#pragma once
// Conversions between MuJoCo's memory conventions and frugal's, in one place (tested through the
// model against MuJoCo in tests/model/test_model.cpp and test_configuration_space.cpp). Plain double
// arrays only, so nothing here needs MuJoCo.
//
// frugal's q and v use MuJoCo's free-joint layout unchanged:
//   q = [p_base (world, m); quat_base (w, x, y, z), base→world; joints (rad)]
//   v = [v_base (world, m/s); ω_base (base frame, rad/s); q̇_joints (rad/s)]
// so state vectors are copied as they are; the conversions needed are for quaternions
// (MuJoCo stores w first, Eigen's storage is x, y, z, w) and rotation matrices (MuJoCo's xmat
// is row-major, Eigen's default is column-major).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace frugal::model {

// MuJoCo quaternion (w, x, y, z) → Eigen (not normalized here).
inline Eigen::Quaterniond quat_from_wxyz(const double* wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}
inline void quat_to_wxyz(const Eigen::Quaterniond& q, double* wxyz) {
  wxyz[0] = q.w();
  wxyz[1] = q.x();
  wxyz[2] = q.y();
  wxyz[3] = q.z();
}

// MuJoCo 3×3 row-major rotation (e.g. site_xmat, xmat) → Eigen.
inline Eigen::Matrix3d rotation_from_rowmajor(const double* m9) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m9);
}

// The base orientation out of a frugal configuration (q[3:7], w first).
inline Eigen::Quaterniond base_quaternion(const Eigen::Ref<const Eigen::VectorXd>& q) {
  return quat_from_wxyz(q.data() + 3);
}

}  // namespace frugal::model
