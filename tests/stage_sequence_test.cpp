// What stages change as a sequence runs: modules sitting a stage out, and reading errors for the
// installation keys.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_reader.h"
#include "scene_run.h"

namespace pipelay {
namespace {

// A 50 m vertical wire holding 20 kN, its top fixed; gravity sits out the second stage only.
const char* kWire = R"(
sections:
  - {name: wire, outer_diameter: 0.04, wall_thickness: 0.0199, youngs_modulus: 1.0e11,
     poisson_ratio: 0.3, density: 7850, EI: 100.0, GJ: 100.0}
lines:
  - {name: cable, section: wire, start: [0, 0, -50], end: [0, 0, 0], elements: 10}
modules: {beam: {}, gravity: {}}
stages:
  - name: STAGE
    inactive_modules: [OFF]
    boundary_conditions:
      - {node: cable.end, fix: all}
      - {node: cable.start, fix: [x, y, rz]}
    loads:
      - {node: cable.start, force: [0, 0, -20000]}
)";

std::string scene(const std::vector<std::pair<std::string, std::string>>& stages) {
  const std::string one = kWire;
  const size_t at = one.find("  - name: STAGE");
  std::string text = one.substr(0, at);
  for (const auto& [name, off] : stages) {
    std::string stage = one.substr(at);
    stage.replace(stage.find("STAGE"), 5, name);
    if (off.empty())
      stage.replace(stage.find("    inactive_modules: [OFF]\n"), 28, "");
    else
      stage.replace(stage.find("OFF"), 3, off);
    text += stage;
  }
  return text;
}

TEST(StageSequence, AModuleSitsAStageOutAndActsAgainAfterwards) {
  const double area = 3.14159265358979323846 / 4 * (0.04 * 0.04 - 0.0002 * 0.0002);
  const double weight = 7850 * area * 9.81 * 50;  // the wire's own
  SceneRun withGravity(parseScene(scene({{"hang", ""}}), "wire.yaml"));
  EXPECT_NEAR(withGravity.figures.at("reaction cable.end Fz"), 20000 + weight, 1e-6 * weight);
  SceneRun without(parseScene(scene({{"hang", ""}, {"weightless", "gravity"}}), "wire.yaml"));
  EXPECT_NEAR(without.figures.at("reaction cable.end Fz"), 20000, 1e-6 * weight);
  SceneRun again(parseScene(scene({{"hang", ""}, {"weightless", "gravity"}, {"back", ""}}), "wire.yaml"));
  EXPECT_NEAR(again.figures.at("reaction cable.end Fz"), 20000 + weight, 1e-6 * weight);
}

// The one problem reading `text` reports.
std::string problem(const std::string& text) {
  try {
    parseScene(text, "wire.yaml");
  } catch (const SceneError& e) {
    return e.problems().size() == 1 ? e.problems()[0] : std::string(e.what());
  }
  return "(none)";
}

TEST(StageSequence, InstallationKeysAreCheckedBeforeAnySolve) {
  const std::string base = scene({{"hang", ""}});
  auto with = [&](const std::string& keys) {
    std::string text = base;
    text.replace(text.find("    boundary_conditions:"), 0, keys);
    return problem(text);
  };
  EXPECT_NE(with("    inactive_modules: [seabed]\n").find("the scene has no module 'seabed'"),
            std::string::npos);
  EXPECT_NE(with("    winch: {segment: cable.wire, pay_out: 1}\n").find("(no line has segments)"),
            std::string::npos);
  EXPECT_NE(with("    release: [cable]\n").find("no segment is named 'cable'"), std::string::npos);
  EXPECT_NE(with("    vessel_speed: 1\n").find("needs the vessel module"), std::string::npos);
  EXPECT_NE(with("    stop_when: {node: cable.start, z_below: -60}\n")
                .find("is a key of dynamic stages; this stage is static"),
            std::string::npos);
}

}  // namespace
}  // namespace pipelay
