#pragma once
// Rotations: Rodrigues (angle-axis) both ways, exact near 0 and near pi, and the lecture's Euler
// convention R = Rx(psi) Ry(phi) Rz(theta) with right-handed elementary rotations
//   Rx(a) = [1 0 0; 0 c -s; 0 s c],  Ry(a) = [c 0 s; 0 1 0; -s 0 c],  Rz(a) = [c -s 0; s c 0; 0 0 1].
#include <Eigen/Core>

namespace stereorig {

// Rotation matrix of the angle-axis vector w (angle = |w| radians, about w / |w|).
Eigen::Matrix3d RodriguesToMatrix(const Eigen::Vector3d& w);
// Angle-axis vector of a rotation matrix, angle in [0, pi]. R must be a rotation (checked to 1e-6;
// throws InvalidArgument otherwise); it is re-orthonormalized before conversion.
Eigen::Vector3d MatrixToRodrigues(const Eigen::Matrix3d& R);

Eigen::Matrix3d RotationX(double angle);
Eigen::Matrix3d RotationY(double angle);
Eigen::Matrix3d RotationZ(double angle);
// R = Rx(psi) Ry(phi) Rz(theta).
Eigen::Matrix3d EulerToMatrix(double psi, double phi, double theta);
// (psi, phi, theta) with phi in [-pi/2, pi/2]; at gimbal lock (|phi| = pi/2) theta is set to 0.
Eigen::Vector3d MatrixToEuler(const Eigen::Matrix3d& R);

// Throws InvalidArgument naming `argument` unless R is orthonormal with det +1 to `tol`.
void RequireRotation(const Eigen::Matrix3d& R, const char* argument, double tol = 1e-6);

}  // namespace stereorig
