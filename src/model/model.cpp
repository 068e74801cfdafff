#include "model/model.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace pipelay {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double PipeSection::outerArea() const { return 0.25 * kPi * outerDiameter * outerDiameter; }

double PipeSection::innerArea() const {
  const double di = outerDiameter - 2.0 * wallThickness;
  return 0.25 * kPi * di * di;
}

double PipeSection::wallArea() const { return outerArea() - innerArea(); }

void PipeSection::deriveStiffness() {
  const double ro = 0.5 * outerDiameter, ri = ro - wallThickness;
  const double I = 0.25 * kPi * (std::pow(ro, 4) - std::pow(ri, 4));
  const double G = youngsModulus / (2.0 * (1.0 + poissonRatio));
  if (EA == 0) EA = youngsModulus * wallArea();
  if (EI == 0) EI = youngsModulus * I;
  if (GJ == 0) GJ = G * 2.0 * I;  // polar moment of a tube J = 2 I
  if (massPerLength == 0) massPerLength = density * wallArea();
}

int Model::addStraightLine(const std::string& name, int section, const Eigen::Vector3d& start,
                           const Eigen::Vector3d& end, const std::vector<double>& lengths) {
  const Eigen::Vector3d chord = end - start;
  const double total = std::accumulate(lengths.begin(), lengths.end(), 0.0);
  if (lengths.empty() || std::abs(total - chord.norm()) > 1e-9 * chord.norm())
    throw std::invalid_argument("line '" + name + "': element lengths do not add up to its length");

  // Reference triad: t1 along the line, t2 horizontal, t3 = t1 x t2 (upwards for a horizontal line).
  const Eigen::Vector3d t1 = chord.normalized();
  Eigen::Vector3d t2 = Eigen::Vector3d::UnitZ().cross(t1);
  t2 = t2.norm() < 1e-8 ? Eigen::Vector3d::UnitY() : t2.normalized();
  Eigen::Matrix3d triad;
  triad << t1, t2, t1.cross(t2);
  const Eigen::Quaterniond q(triad);

  Line line;
  line.name = name;
  line.firstNode = nodeCount();
  line.firstElement = elementCount();
  line.elementCount = static_cast<int>(lengths.size());
  double s = 0;
  referencePosition.push_back(start);
  referenceRotation.push_back(q);
  for (double length : lengths) {
    s += length;
    BeamElement element;
    element.node[0] = nodeCount() - 1;
    element.node[1] = nodeCount();
    element.section = section;
    element.restLength = length;
    element.line = static_cast<int>(lines.size());
    elements.push_back(element);
    referencePosition.push_back(start + (s / total) * chord);
    referenceRotation.push_back(q);
  }
  line.lastNode = nodeCount() - 1;

  std::vector<int> all(line.lastNode - line.firstNode + 1);
  std::iota(all.begin(), all.end(), line.firstNode);
  nodeSets[name + ".start"] = {line.firstNode};
  nodeSets[name + ".end"] = {line.lastNode};
  nodeSets[name + ".all"] = all;
  for (int k = 0; k <= line.lastNode - line.firstNode; ++k)
    nodeSets[name + ".node" + std::to_string(k)] = {line.firstNode + k};
  lines.push_back(line);
  return static_cast<int>(lines.size()) - 1;
}

void Model::addSegment(const std::string& name, int section, int first, int count) {
  const Line& line = lines.back();
  if (first < 0 || count < 1 || first + count > line.elementCount)
    throw std::invalid_argument("line '" + line.name + "': segment '" + name + "' out of range");
  Segment segment;
  segment.name = line.name + "." + name;
  segment.line = static_cast<int>(lines.size()) - 1;
  segment.firstElement = line.firstElement + first;
  segment.elementCount = count;
  std::vector<int> all;
  for (int e = segment.firstElement; e < segment.firstElement + count; ++e) {
    elements[e].section = section;
    all.push_back(elements[e].node[0]);
  }
  all.push_back(elements[segment.firstElement + count - 1].node[1]);
  nodeSets[segment.name + ".start"] = {all.front()};
  nodeSets[segment.name + ".end"] = {all.back()};
  nodeSets[segment.name + ".all"] = all;
  segments.push_back(segment);
}

}  // namespace pipelay
