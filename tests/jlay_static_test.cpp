// The paper's static J-lay (Sections 8.3-8.4, Table 5) through inputs/paper/jlay_static_8_3.yaml:
// against Offpipe and the paper, against the effective-tension balance, and with automatic
// sub-stepping against fine steps.
#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "io/scene_reader.h"
#include "model/build_model.h"
#include "scene_run.h"
#include "stages/stage_runner.h"

namespace pipelay {
namespace {

Scene jlay() { return readScene(std::string(PIPELAY_SOURCE_DIR) + "/inputs/paper/jlay_static_8_3.yaml"); }

TEST(JlayStatic, MatchesTable5) {
  SceneRun run(jlay());
  // Table 5 is the state after the lift (the paper's Figure 9).
  const double tension = run.figures.at("stage lift pipe top tension");
  const double reaction = run.figures.at("stage lift pipe top reaction");
  const double angle = run.figures.at("stage lift pipe departure angle");
  // Offpipe's top tension is the axial (effective) tension: ours within 0.2 %. The paper's 61.86
  // kN is the whole top reaction, which also carries the end's shear: ours within 0.2 %.
  EXPECT_NEAR(tension, 59.92, 0.002 * 59.92);
  EXPECT_NEAR(reaction, 61.86, 0.002 * 61.86);
  // Departure angle: Offpipe 51.73, paper 51.60 deg; 20 ten-metre elements, within 0.15 deg.
  EXPECT_NEAR(angle, 51.60, 0.15);
  EXPECT_NEAR(angle, 51.73, 0.15);
  // Maximum strain: Offpipe 0.1534 %, paper 0.1539 %; ours within 1 % (the peak strain of a
  // 20-element mesh sits at a node; 200 elements converge to 0.1522 %).
  double strain = 0;
  for (int e = 0; e < run.model.elementCount(); ++e) strain = std::max(strain, run.column("strain", e));
  EXPECT_NEAR(100 * strain, 0.1534, 0.01 * 0.1534);
  // The stage moved the whole pipe: no axial friction lets it slide 1 m towards the vessel.
  EXPECT_NEAR(run.figures.at("pipe.end x"), 1.0, 1e-9);
}

TEST(JlayStatic, EffectiveTensionRisesBySubmergedWeightTimesHeight) {
  // With no axial friction the bottom tension (25 kN) reaches the touchdown unchanged; from there
  // T_e grows by the submerged weight times the rise in water and the dry weight times the rise in
  // air (exact for a cable; for a beam up to the bending term M^2 / 2EI at the ends, ~0 here).
  SceneRun run(jlay());
  const PipeSection& s = run.model.sections[0];
  const double dry = s.massPerLength * 9.81, submerged = dry - s.outerArea() * 1025 * 9.81;
  const Configuration& c = run.runner->configuration();
  const int top = run.model.elementCount() - 1;
  const double zTop = 0.5 * (c.position[top].z() + c.position[top + 1].z());
  const double zBottom = c.position[0].z();
  const double expected = 25e3 + submerged * (0 - zBottom) + dry * zTop;
  EXPECT_NEAR(run.column("effective tension", top), expected, 0.002 * expected);
  EXPECT_NEAR(run.column("effective tension", 0), 25e3, 1e-6 * 25e3);
}

TEST(JlayStatic, OneLargeStepIsCutBackAndAgreesWithFineSteps) {
  Scene coarse = jlay(), fine = jlay();
  coarse.stages.resize(2);
  fine.stages.resize(2);
  coarse.stages[1].loadFactors = {1.0};  // lift 60 m in one go: Newton alone cannot
  fine.stages[1].loadFactors.clear();
  for (int i = 1; i <= 20; ++i) fine.stages[1].loadFactors.push_back(i / 20.0);
  SceneRun a(std::move(coarse)), b(std::move(fine));
  EXPECT_GT(a.figures.at("stage lift steps"), 1.0);  // it was cut back, automatically
  const Configuration &ca = a.runner->configuration(), &cb = b.runner->configuration();
  for (int n = 0; n < a.model.nodeCount(); ++n)
    EXPECT_LT((ca.position[n] - cb.position[n]).norm(), 1e-6) << "node " << n;
  EXPECT_NEAR(a.figures.at("pipe top tension"), b.figures.at("pipe top tension"), 1e-6);
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

TEST(JLayStatic, EffectiveTensionBuoyancyGivesThePressureModelsLay) {
  // Sparks: a pipe's equilibrium under hydrostatic pressure is that under the effective tension
  // with Archimedes as a vertical load. The two buoyancy models must give the same J-lay; they
  // differ in the discretisation only (top tension 6e-6, strain 1e-5 apart here).
  Scene pressure = jlay();
  Scene effective = jlay();
  for (auto& [name, parameters] : effective.modules)
    if (name == "buoyancy") parameters.set("model", std::string("effective_tension"));
  SceneRun a(pressure), b(effective);
  EXPECT_NEAR(b.figures.at("pipe top tension"), a.figures.at("pipe top tension"),
              1e-4 * a.figures.at("pipe top tension"));
  EXPECT_NEAR(b.figures.at("pipe departure angle"), a.figures.at("pipe departure angle"), 1e-3);
  EXPECT_NEAR(b.figures.at("max strain"), a.figures.at("max strain"), 1e-3 * a.figures.at("max strain"));
  EXPECT_EQ(b.figures.at("pipe touchdown node"), a.figures.at("pipe touchdown node"));
}

}  // namespace
}  // namespace pipelay
