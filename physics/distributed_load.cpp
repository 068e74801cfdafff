#include "distributed_load.h"

#include "vector3.h"

namespace pipelay {

void addUniformLineLoad(const EvaluationContext& c, int e, const Eigen::Vector3d& q,
                        ContributionSink& sink) {
  const BeamElement& element = c.model.elements[e];
  const int a = element.node[0], b = element.node[1];
  const double L0 = element.restLength;
  const Eigen::Vector3d chord = c.configuration.position[b] - c.configuration.position[a];
  const double L = chord.norm();
  const Eigen::Vector3d e1 = chord / L;
  const double m = L0 * L0 / 12.0;

  Vector12d r;
  r << -0.5 * L0 * q, -m * e1.cross(q), -0.5 * L0 * q, m * e1.cross(q);
  if (!sink.wantsTangent()) {
    sink.addPair(a, b, r, nullptr);
    return;
  }
  // d(e1 x q) = -~q de1,  de1 = (I - e1 e1^T)/L (du2 - du1); residual moment at node 1 is -m e1 x q.
  // ~q (I - e1 e1^T) = ~q - (q x e1) e1^T: an outer product instead of a 3x3 matrix product.
  const Eigen::Matrix3d dM = (m / L) * (skew(q) - cross3(q, e1) * e1.transpose());
  Matrix12d K = Matrix12d::Zero();
  K.block<3, 3>(3, 0) = -dM;
  K.block<3, 3>(3, 6) = dM;
  K.block<3, 3>(9, 0) = dM;
  K.block<3, 3>(9, 6) = -dM;
  sink.addPair(a, b, r, &K);
}

}  // namespace pipelay
