// Rotations of the configuration (model/configuration.h): the batched rotation vectors between two
// sets of triads against the one-at-a-time rotationVector they replace.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "model/configuration.h"

namespace pipelay {
namespace {

Eigen::Quaterniond randomRotation(std::mt19937& rng, double angle) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
}

// Relative rotations over the whole range the batch must cover: none, below the 1e-8 series
// switch, small, either side of the reduction at tan(pi/8) of atan's argument (angles of 2 atan(t):
// 0.785 rad and the 2 atan(1) = pi/2 where s = w), near pi, and pi; each from a random reference,
// and as -q too (the same rotation, w < 0). 19 of each: two full batches of eight and a partial one.
// Tolerance 1e-15 rad per component: both are within a few ulp of the exact vector (1 ulp of pi is
// 4.4e-16), the batch's atan within 2 ulp of libm's, its other arithmetic the same to round-off.
TEST(Configuration, RotationVectorsBetweenTriadsMatchRotationVectorOneAtATime) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> angles = {0.0, 1e-12, 3e-9, 1e-6, 0.01, 0.3, 0.785, 0.786, 1.5707963,
                                1.5707964, 2.0, 3.0, 3.14159, 3.141592653589793};
  while (angles.size() < 19) angles.push_back(3.14159 * u(rng));
  for (bool negated : {false, true}) {
    std::vector<Eigen::Quaterniond> q, from;
    for (double angle : angles) {
      from.push_back(randomRotation(rng, 3.0 * u(rng)));
      Eigen::Quaterniond turned = randomRotation(rng, angle) * from.back();
      if (negated) turned.coeffs() = -turned.coeffs();
      q.push_back(turned);
    }
    std::vector<Eigen::Vector3d> batch(q.size());
    rotationVectorsBetween(static_cast<int>(q.size()), q.data(), from.data(), batch.data());
    for (size_t i = 0; i < q.size(); ++i) {
      const Eigen::Vector3d one = rotationVector(q[i] * from[i].inverse());
      EXPECT_LT((batch[i] - one).cwiseAbs().maxCoeff(), 1e-15)
          << "angle " << angles[i] << (negated ? ", -q" : "") << ": " << batch[i].transpose()
          << " against " << one.transpose();
      EXPECT_NEAR(batch[i].norm(), angles[i], 1e-7) << "angle " << angles[i];
    }
  }
}

}  // namespace
}  // namespace pipelay
