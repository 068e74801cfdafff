#include "distributed_load.h"

#include <algorithm>

namespace pipelay {

void addUniformLineLoads(const EvaluationContext& c, const int* elements, int count,
                         const Eigen::Vector3d* q, ContributionSink& sink) {
  using Vector3 = Eigen::Matrix<Lanes, 3, 1>;
  using Matrix3 = Eigen::Matrix<Lanes, 3, 3>;
  // Element l into lane l; the lanes from count on repeat the first element.
  Vector3 chord, load;
  Lanes restLength;
  int nodeA[Lanes::kCount], nodeB[Lanes::kCount];
  for (int l = 0; l < Lanes::kCount; ++l) {
    const int i = l < count ? l : 0;
    const BeamElement& element = c.model.elements[elements[i]];
    nodeA[l] = element.node[0];
    nodeB[l] = element.node[1];
    const Eigen::Vector3d x = c.configuration.position[nodeB[l]] - c.configuration.position[nodeA[l]];
    for (int k = 0; k < 3; ++k) {
      chord[k].set(l, x[k]);
      load[k].set(l, q[i][k]);
    }
    restLength.set(l, element.restLength);
  }
  const Lanes L = sqrt(chord.squaredNorm());
  const Vector3 e1 = chord / L;
  const Lanes m = restLength * restLength / 12.0;
  const Vector3 moment = e1.cross(load);
  Vector12Lanes r;
  r.segment<3>(0) = (-0.5 * restLength) * load;
  r.segment<3>(3) = -m * moment;
  r.segment<3>(6) = (-0.5 * restLength) * load;
  r.segment<3>(9) = m * moment;
  if (!sink.wantsTangent()) return sink.addPairs(count, nodeA, nodeB, r.data(), nullptr);
  // d(e1 x q) = -~q de1,  de1 = (I - e1 e1^T)/L (du2 - du1); residual moment at node 1 is -m e1 x q.
  // ~q (I - e1 e1^T) = ~q - (q x e1) e1^T: an outer product instead of a 3x3 matrix product.
  Matrix3 skewLoad;
  skewLoad << Lanes(0.0), -load.z(), load.y(), load.z(), Lanes(0.0), -load.x(), -load.y(),
      load.x(), Lanes(0.0);
  const Matrix3 dM = (m / L) * (skewLoad - load.cross(e1) * e1.transpose());
  Matrix12Lanes K;
  K.setZero();
  K.block<3, 3>(3, 0) = -dM;
  K.block<3, 3>(3, 6) = dM;
  K.block<3, 3>(9, 0) = dM;
  K.block<3, 3>(9, 6) = -dM;
  sink.addPairs(count, nodeA, nodeB, r.data(), K.data());
}

void addUniformLineLoad(const EvaluationContext& c, int e, const Eigen::Vector3d& q,
                        ContributionSink& sink) {
  addUniformLineLoads(c, &e, 1, &q, sink);
}

}  // namespace pipelay
