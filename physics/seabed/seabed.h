// The `seabed` module: penalty contact of the pipe's outer surface with the seabed, with Coulomb
// friction (formulation.md §6, de Vries (43)-(49)).
//
//  - Seabed: flat at z = surface_level - water_depth; a plane through a point with a normal; or a
//    profile of depth against horizontal distance along a direction (linear between points).
//  - Contact at the nodes: gap = n.(x - seabed) - D/2; in contact (gap < 0) the node gets
//    -penalty * gap along n (the paper's penalty is per node, N/m). Whether a node is in contact
//    follows its gap at each iterate, so the state is fixed within one Newton iteration.
//  - Friction with separate axial and lateral coefficients (the paper models lateral only: set
//    axial_friction: 0, the default). The tangential "gap" is the node's displacement from its
//    stick anchor, split along the pipe's axis on the seabed and across it; the stick stiffness
//    is mu * penalty per direction (the paper's), and slip starts on the ellipse
//    (f_a / mu_a)^2 + (f_l / mu_l)^2 = F_n^2 (Coulomb's circle when mu_a = mu_l).
//  - Or, with `mobilisation_distance` d_m, the stick stiffness is mu * F_n / d_m: friction is fully
//    mobilised after a tangential displacement d_m whatever the normal force (the way soil data is
//    given). Why it matters: Newton cycles on a stick-slip law whose stick stiffness exceeds the
//    rest of the node's tangent (in a time step mostly its inertia, m / (beta dt^2) ~ 4e5 N/m in
//    the dynamic J-lay): from one slip side it lands on the other, mu F_n / k apart. The paper's
//    mu p (5e7 N/m) is such a case; d_m of a few mm keeps the stick stiffness below the inertia.
//  - Anchors are history: they move only when a step is accepted (commit), so a rejected, cut-back
//    step starts again from the same anchors.
//  - A time step's first iterate: where the penalty is stiffer than the pipe's bending, a node in
//    contact is predicted to move along the normal by at most its penetration (correctPrediction).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "environment.h"
#include "module.h"
#include "parameters.h"

namespace pipelay {

// The seabed's geometry: the plane that holds the seabed under a horizontal position.
class SeabedSurface {
 public:
  struct Plane {
    Eigen::Vector3d point, normal;  // normal: unit, upwards
  };
  static SeabedSurface flat(double z);
  static SeabedSurface plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);
  // depth (positive down from the surface) at distances along the horizontal direction from origin.
  static SeabedSurface profile(double surface, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, std::vector<double> distance,
                               std::vector<double> depth);
  Plane planeUnder(const Eigen::Vector3d& x) const;

 private:
  enum class Kind { Plane, Profile } kind_ = Kind::Plane;
  Plane plane_;
  double surface_ = 0;
  Eigen::Vector3d origin_, direction_;
  std::vector<double> distance_, depth_;
};

struct FrictionCoefficients {
  double axial = 0, lateral = 0;
  double mobilisation = 0;  // m; 0: the paper's stick stiffness mu * penalty
};

// What one node meets: the force on it (external) and its derivative w.r.t. its position.
struct NodeContact {
  bool touching = false;
  bool slipping = false;
  double normalForce = 0;  // N, >= 0
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Matrix3d dForce = Eigen::Matrix3d::Zero();
  Eigen::Vector3d slipGap = Eigen::Vector3d::Zero();  // tangential gap brought back to the slip limit
};

// The contact and friction force at a node: penalty p, outer radius r, anchor and the friction
// directions (axial a, lateral l, both in the seabed plane).
NodeContact nodeContact(const Eigen::Vector3d& x, const SeabedSurface& seabed, double penalty,
                        double radius, const FrictionCoefficients& mu, const Eigen::Vector3d& anchor,
                        const Eigen::Vector3d& axial, const Eigen::Vector3d& lateral);

class Seabed : public PhysicsModule {
 public:
  Seabed(const ModuleParameters& parameters, const Model& model, const Environment& environment);
  std::string name() const override { return "seabed"; }
  void addContributions(const EvaluationContext& context, ContributionSink& sink) const override;
  bool actsAtStepEnd() const override { return true; }  // contact: see PhysicsModule
  // Where the penalty is stiffer than the pipe's bending, the predictor of a time step moves a
  // node in contact along the seabed's normal by at most its penetration, and one above it down to
  // the seabed at most (see seabed.cpp).
  void correctPrediction(const EvaluationContext& start, std::vector<double>& increment) const override;
  void commit(const EvaluationContext& context) override;
  // The friction anchors and directions of every node.
  void saveState(ModuleState& state) const override;
  void restoreState(const ModuleState& state) override;
  // Per element: the seabed reaction per metre (the nodes' contact forces over their lengths).
  void addElementResults(const EvaluationContext& context, ElementResults& results) const override;
  // The lay-analysis figures of every line that rests on the seabed: top tension (the reaction
  // along the pipe's axis at its last node) and the whole top reaction, departure angle from the
  // horizontal, touchdown point (the contact node nearest the top), layback (horizontal distance
  // from touchdown to top), suspended length, total seabed reaction.
  void addSummary(const EvaluationContext& context, const std::vector<Vector6d>& reactions,
                  SummaryLines& lines) const override;

 private:
  NodeContact contactAt(const EvaluationContext& c, int node) const;
  // Its normal force alone (> 0: touching), for the results and the figures.
  double normalForceAt(const EvaluationContext& c, int node) const;
  void refreshDirections(const EvaluationContext& c, int node);

  SeabedSurface surface_;
  double penalty_;
  FrictionCoefficients mu_;
  std::vector<double> radius_;                      // per node: outer radius of its pipe
  // Per node: whether the penalty is stiffer than the pipe's bending there (correctPrediction).
  std::vector<char> onItsSpring_;
  std::vector<Eigen::Vector3d> anchor_, axial_, lateral_;  // per node: friction history
  mutable std::vector<double> force_, tributary_;          // addElementResults' scratch
};

}  // namespace pipelay
