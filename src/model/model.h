// The static description of a structure: pipe sections, nodes with their reference frames, beam
// elements and named node sets. Nothing here changes during a solve; everything that evolves lives
// in Configuration (configuration.h), so a checkpoint only needs that object.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace pipelay {

// A pipe's cross-section. Stiffnesses are derived from the geometry and material unless the scene
// overrides them (a coated pipe or an umbilical has stiffnesses no steel tube formula gives).
struct PipeSection {
  std::string name;
  double outerDiameter = 0;  // m
  double wallThickness = 0;  // m
  double youngsModulus = 0;  // Pa
  double poissonRatio = 0;   // -
  double density = 0;        // kg/m^3 of the wall material
  double EA = 0, EI = 0, GJ = 0;  // N, N m^2, N m^2 (derived or overridden)
  double massPerLength = 0;       // kg/m of the wall (derived or overridden)
  double contentsDensity = 0;     // kg/m^3 of what fills the bore (0: empty)
  bool cable = false;             // a wire rope: no checks on its bending (CorotationalBeam)

  double outerArea() const;  // m^2, area enclosed by the outer surface
  double innerArea() const;  // m^2, bore area
  double wallArea() const;   // m^2
  // kg/m of wall and contents: what gravity pulls on.
  double totalMassPerLength() const { return massPerLength + contentsDensity * innerArea(); }
  // Fills EA, EI, GJ and massPerLength from geometry and material where they are still zero.
  void deriveStiffness();
};

struct BeamElement {
  int node[2] = {0, 0};
  int section = 0;
  double restLength = 0;  // L0, m
  int line = 0;           // index of the line this element belongs to
  bool active = true;     // false once released (a stage's `release`): it no longer acts
};

struct Line {
  std::string name;
  int firstNode = 0, lastNode = 0;        // node range [firstNode, lastNode]
  int firstElement = 0, elementCount = 0;  // element range
};

// A named part of a line (a pipe and its A&R cable, say): elements [firstElement, + elementCount),
// named "<line>.<segment>" here and in node sets.
struct Segment {
  std::string name;
  int line = 0;
  int firstElement = 0, elementCount = 0;
};

struct Model {
  std::vector<PipeSection> sections;
  std::vector<Eigen::Vector3d> referencePosition;    // X0 per node
  std::vector<Eigen::Quaterniond> referenceRotation;  // initial triad per node: columns t1 t2 t3
  std::vector<BeamElement> elements;
  std::vector<Line> lines;
  // Named node sets: "<line>.start", "<line>.end", "<line>.all" and "<line>.node<k>" (k from 0 at
  // the start) exist for every line.
  std::map<std::string, std::vector<int>> nodeSets;

  int nodeCount() const { return static_cast<int>(referencePosition.size()); }
  int elementCount() const { return static_cast<int>(elements.size()); }

  // Adds a straight line of elements from start to end with the given element lengths (which must
  // sum to |end - start|); nodal triads get t1 along the line, t2 horizontal (global y for a vertical
  // line) and t3 = t1 x t2. Returns the line's index.
  int addStraightLine(const std::string& name, int section, const Eigen::Vector3d& start,
                      const Eigen::Vector3d& end, const std::vector<double>& elementLengths);
  // Names elements [first, first + count) of the last line added a segment, with node sets
  // <line>.<name>.start, .end and .all, and gives them `section`.
  void addSegment(const std::string& name, int section, int first, int count);
  std::vector<Segment> segments;
};

}  // namespace pipelay
