// Fixed-size vector types shared by every part of core/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace graspd {

using Vec3 = Eigen::Vector3d;
// A wrench (force, torque / rho) or a direction in wrench space.
using Vec6 = Eigen::Matrix<double, 6, 1>;

}  // namespace graspd
