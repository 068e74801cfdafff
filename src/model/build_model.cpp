#include "model/build_model.h"

#include <stdexcept>

namespace pipelay {

Model buildModel(const Scene& scene) {
  Model model;
  for (const SectionSpec& s : scene.sections) {
    PipeSection section;
    section.name = s.name;
    section.outerDiameter = s.outerDiameter;
    section.wallThickness = s.wallThickness;
    section.youngsModulus = s.youngsModulus;
    section.poissonRatio = s.poissonRatio;
    section.density = s.density;
    section.EA = s.EA;
    section.EI = s.EI;
    section.GJ = s.GJ;
    section.massPerLength = s.massPerLength;
    section.contentsDensity = s.contentsDensity;
    section.cable = s.cable;
    section.deriveStiffness();
    model.sections.push_back(section);
  }
  auto sectionIndex = [&](const std::string& name, const std::string& line) {
    for (size_t i = 0; i < model.sections.size(); ++i)
      if (model.sections[i].name == name) return static_cast<int>(i);
    throw std::invalid_argument("line '" + line + "': unknown section '" + name + "'");
  };
  for (const LineSpec& line : scene.lines) {
    if (line.segments.empty()) {
      model.addStraightLine(line.name, sectionIndex(line.section, line.name), line.start, line.end,
                            line.elementLengths);
      continue;
    }
    model.addStraightLine(line.name, sectionIndex(line.elementSections.front(), line.name),
                          line.start, line.end, line.elementLengths);
    for (const SegmentSpec& s : line.segments)
      model.addSegment(s.name, sectionIndex(line.elementSections[s.firstElement], line.name),
                       s.firstElement, s.elementCount);
  }
  return model;
}

}  // namespace pipelay
