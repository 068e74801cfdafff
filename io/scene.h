// A scene as plain C++ data: what the YAML file says, validated, with defaults filled in. The reader
// (scene_reader.h) builds it; the model builder and stage drivers consume it. SI units throughout.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "environment.h"
#include "parameters.h"
#include "solver/nonlinear_problem.h"

namespace pipelay {

struct SectionSpec {
  std::string name;
  double outerDiameter = 0, wallThickness = 0, youngsModulus = 0, poissonRatio = 0, density = 0;
  // Overrides of the derived values; 0 means "derive from geometry and material".
  double EA = 0, EI = 0, GJ = 0, massPerLength = 0;
  double contentsDensity = 0;  // kg/m^3 of what fills the bore
  bool cable = false;          // a wire rope: bending does not matter
};

// A part of a line with its own section (`segments:`): elements [firstElement, + elementCount).
struct SegmentSpec {
  std::string name;
  int firstElement = 0, elementCount = 0;
};

struct LineSpec {
  std::string name;
  std::string section;  // of every element, unless `segments` gives them
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
  std::vector<double> elementLengths;  // from `elements: N` (equal) or `element_lengths: [...]`
  std::vector<std::string> elementSections;  // per element with segments; empty otherwise
  std::vector<SegmentSpec> segments;
};

// Which nodes a boundary condition or load applies to: a node set name ("pipe.end") as written.
struct NodeRef {
  std::string set;
  std::string where;  // "file:line:col" of the reference, for errors found later
};

struct BoundaryConditionSpec {
  NodeRef node;
  std::array<bool, 6> fixed{};  // x y z rx ry rz held at their values at the start of the stage
  std::optional<Eigen::Vector3d> displacement;  // target x - X0, reached linearly over the stage
  std::optional<Eigen::Vector3d> rotation;      // target rotation vector from the reference triad
  bool followVessel = false;  // translations follow the vessel's hang-off point
};

struct NodalLoadSpec {
  NodeRef node;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, ramped over the stage
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m, ramped over the stage
  bool follower = false;  // true: force and moment turn with the node's triad
};

// A winch on the vessel paying a segment (the A&R cable) out (> 0) or in (< 0): its unstretched
// length changes by payOut over the stage, or at `speed` m/s through a dynamic stage.
struct WinchSpec {
  std::string segment;  // "<line>.<segment>"
  double payOut = 0;    // m over the stage
  double speed = 0;     // m/s (dynamic stages)
  bool bySpeed = false;
  double ramp = 0;      // s: the speed builds up smoothly over this time (dynamic stages)
};

// Ends a dynamic stage early: when any node of the set gets below (or above) a height.
struct StopCondition {
  NodeRef node;
  double height = 0;  // z, m
  bool below = true;
};

struct StageSpec {
  std::string name;
  std::string type = "static";      // "static" or "dynamic"
  std::vector<double> loadFactors;  // static: increasing, ending at 1 (`load_steps: N`: 1/N ... 1)
  double duration = 0;              // dynamic: simulated time, s
  double timeStep = 0;              // dynamic: s
  double alpha = -0.05;             // dynamic: HHT-alpha in [-1/3, 0]
  int outputEvery = 1;              // dynamic: a VTK frame every this many steps
  bool consistentMass = false;      // dynamic: the pipe's consistent translational mass
  double rayleighMass = 0;          // dynamic: Rayleigh damping C = a0 M + a1 K: a0, 1/s
  double rayleighStiffness = 0;     // dynamic: a1, s (K: the beam's tangent stiffness)
  std::vector<NodeRef> history;     // dynamic: nodes whose displacements history.csv records
  int checkpointEvery = 0;          // dynamic: a checkpoint every this many steps (0: none)
  double checkpointInterval = 0;    // dynamic: a checkpoint every this much simulated time, s
  std::vector<BoundaryConditionSpec> boundaryConditions;
  std::vector<NodalLoadSpec> loads;
  std::optional<WinchSpec> winch;
  std::vector<std::string> release;     // segments taken out of the model from this stage on
  std::optional<StopCondition> stopWhen;  // dynamic stages
  std::optional<double> vesselSpeed;      // the vessel's forward speed from this stage on, m/s
  std::vector<std::string> inactiveModules;  // modules of the scene that sit this stage out
};

struct OutputSpec {
  bool csv = true;
  bool vtk = true;
};

struct Scene {
  std::string path;  // the scene file, as given
  std::string hash;  // FNV-1a of the scene's text (checkpoints record it)
  std::string title;
  Environment environment;
  std::vector<SectionSpec> sections;
  std::vector<LineSpec> lines;
  // Modules the scene names, in catalogue order, with their validated parameters.
  std::vector<std::pair<std::string, ModuleParameters>> modules;
  NewtonSettings solver;
  OutputSpec output;
  std::vector<StageSpec> stages;
};

}  // namespace pipelay
