// Scene input: a valid scene's values and defaults, and one test per class of bad input, each
// checking that the message names the right file:line:col and key path.
#include "io/scene_reader.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <string>
#include <vector>

#include "catalogue.h"
#include "io/scene_reader_detail.h"
#include "solver/nox_solver.h"
#include "test_files.h"

namespace pipelay {
namespace {

// A small valid scene; the tests below break it one place at a time.
const std::string kBase = R"(title: "Cantilever"
environment:
  gravity: 9.81
sections:
  - name: pipe
    outer_diameter: 0.32385
    wall_thickness: 0.0175
    youngs_modulus: 207e9
    poisson_ratio: 0.3
    density: 7850
lines:
  - name: pipe
    section: pipe
    start: [0, 0, 0]
    end: [100, 0, 0]
    elements: 20
modules:
  beam: {}
  gravity:
stages:
  - name: roll
    load_steps: 4
    boundary_conditions:
      - node: pipe.start
        fix: all
    loads:
      - node: pipe.end
        force: [0, 0, -1000]
)";

// "test.yaml:LINE:COL" of the first occurrence of `needle` in `text`, plus `offset` columns.
std::string at(const std::string& text, const std::string& needle, int offset = 0) {
  const size_t pos = text.find(needle);
  if (pos == std::string::npos) throw std::logic_error("test scene lacks '" + needle + "'");
  int line = 1, column = 1;
  for (size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "test.yaml:" + std::to_string(line) + ":" + std::to_string(column + offset);
}

// A catalogue with every parameter kind, bound and environment key, independent of the real one.
const std::vector<ModuleInfo>& testCatalogue() {
  static const std::vector<ModuleInfo> catalogue = [] {
    std::vector<ModuleInfo> c(5);
    c[0].name = "beam";
    c[0].doc = "Beam elements.";
    c[1].name = "gravity";
    c[1].doc = "Weight.";
    c[1].environmentKeys = {"gravity"};
    c[2].name = "seabed";
    c[2].doc = "Seabed contact.";
    c[2].environmentKeys = {"water_depth", "surface_level"};
    ParameterSpec stiffness;
    stiffness.name = "stiffness";
    stiffness.doc = "contact stiffness, N/m^2";
    stiffness.required = true;
    stiffness.minimum = 0;
    stiffness.minimumExclusive = true;
    ParameterSpec friction;
    friction.name = "friction";
    friction.doc = "friction coefficient";
    friction.defaultValue = 0.5;
    friction.minimum = 0;
    friction.maximum = 1;
    ParameterSpec model;
    model.name = "model";
    model.kind = ParameterKind::String;
    model.doc = "contact law";
    model.defaultValue = std::string("linear");
    model.choices = {"linear", "plastic"};
    ParameterSpec active;
    active.name = "active";
    active.kind = ParameterKind::Boolean;
    active.doc = "switch";
    active.defaultValue = true;
    ParameterSpec profile;
    profile.name = "profile";
    profile.kind = ParameterKind::NumberList;
    profile.doc = "depths";
    profile.minimum = 0;
    ParameterSpec tags;
    tags.name = "tags";
    tags.kind = ParameterKind::StringList;
    tags.doc = "labels";
    c[2].parameters = {stiffness, friction, model, active, profile, tags};
    c[3].name = "line_load";
    c[3].doc = "Uniform line load.";
    ParameterSpec q;
    q.name = "q";
    q.kind = ParameterKind::Vector3;
    q.doc = "load per length";
    q.required = true;
    c[3].parameters = {q};
    c[4].name = "buoyancy";
    c[4].doc = "Buoyancy of the submerged pipe.";
    c[4].environmentKeys = {"water_density", "water_depth", "surface_level"};
    return c;
  }();
  return catalogue;
}

// The problems reading `text` reports (none when it parses).
std::vector<std::string> problemsOf(const std::string& text, bool testModules = false) {
  try {
    if (testModules)
      detail::parseSceneWithCatalogue(text, "test.yaml", testCatalogue());
    else
      parseScene(text, "test.yaml");
  } catch (const SceneError& e) {
    return e.problems();
  }
  return {};
}

// Passes when one problem is exactly `expected`, or (partial) starts with it.
::testing::AssertionResult hasProblem(const std::vector<std::string>& problems,
                                      const std::string& expected, bool partial = false) {
  for (const std::string& p : problems)
    if (p == expected || (partial && p.compare(0, expected.size(), expected) == 0))
      return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure();
  failure << "no problem " << (partial ? "starting with" : "equal to") << "\n  " << expected
          << "\namong the " << problems.size() << " reported:";
  for (const std::string& p : problems) failure << "\n  " << p;
  return failure;
}

TEST(SceneReader, ValidSceneHasItsValuesAndDefaults) {
  const std::string text =
      replaced(replaced(replaced(kBase, "  gravity:\n",
                                 "  line_load: {q: [0, 0, -100], lines: [pipe]}\n  gravity:\n"),
                        "elements: 20\n",
                        "elements: 20\n  - name: riser\n    section: pipe\n    start: [100, 0, 0]\n"
                        "    end: [100, 0, 50]\n    element_lengths: [10, 15, 25]\n"),
               "        force: [0, 0, -1000]\n",
               "        force: [0, 0, -1000]\n        follower: true\n"
               "  - name: lift\n    load_steps: [0.25, 0.5, 1]\n    boundary_conditions:\n"
               "      - node: riser.start\n        fix: [x, y]\n"
               "      - node: riser.end\n        displacement: [0, 0, 10]\n"
               "        rotation: [0, 3.14159, 0]\n");
  const Scene scene = parseScene(text, "test.yaml");

  EXPECT_EQ(scene.path, "test.yaml");
  EXPECT_EQ(scene.title, "Cantilever");
  EXPECT_DOUBLE_EQ(scene.environment.gravity, 9.81);
  EXPECT_DOUBLE_EQ(scene.environment.waterDensity, 1025.0);  // default
  EXPECT_DOUBLE_EQ(scene.environment.waterDepth, 0.0);       // default: no water

  ASSERT_EQ(scene.sections.size(), 1u);
  const SectionSpec& s = scene.sections[0];
  EXPECT_EQ(s.name, "pipe");
  EXPECT_DOUBLE_EQ(s.outerDiameter, 0.32385);
  EXPECT_DOUBLE_EQ(s.wallThickness, 0.0175);
  EXPECT_DOUBLE_EQ(s.youngsModulus, 207e9);
  EXPECT_DOUBLE_EQ(s.poissonRatio, 0.3);
  EXPECT_DOUBLE_EQ(s.density, 7850);
  EXPECT_EQ(s.EA, 0.0);  // derive
  EXPECT_EQ(s.massPerLength, 0.0);

  ASSERT_EQ(scene.lines.size(), 2u);
  EXPECT_EQ(scene.lines[0].name, "pipe");
  EXPECT_EQ(scene.lines[0].section, "pipe");
  EXPECT_TRUE(scene.lines[0].end.isApprox(Eigen::Vector3d(100, 0, 0)));
  ASSERT_EQ(scene.lines[0].elementLengths.size(), 20u);
  for (double l : scene.lines[0].elementLengths) EXPECT_DOUBLE_EQ(l, 5.0);
  EXPECT_EQ(scene.lines[1].elementLengths, (std::vector<double>{10, 15, 25}));

  // Catalogue order, whatever the scene's order.
  ASSERT_EQ(scene.modules.size(), 3u);
  EXPECT_EQ(scene.modules[0].first, "beam");
  EXPECT_EQ(scene.modules[1].first, "gravity");
  EXPECT_EQ(scene.modules[2].first, "line_load");
  EXPECT_TRUE(scene.modules[2].second.vector3("q").isApprox(Eigen::Vector3d(0, 0, -100)));
  EXPECT_EQ(scene.modules[2].second.strings("lines"), std::vector<std::string>{"pipe"});

  const NewtonSettings defaults;
  EXPECT_EQ(scene.solver.maxIterations, defaults.maxIterations);
  EXPECT_EQ(scene.solver.linearSolver, "default");
  EXPECT_EQ(scene.solver.relativeUpdateTolerance, defaults.relativeUpdateTolerance);
  EXPECT_TRUE(scene.solver.lineSearchFallback);
  EXPECT_TRUE(scene.output.csv);
  EXPECT_TRUE(scene.output.vtk);

  ASSERT_EQ(scene.stages.size(), 2u);
  const StageSpec& roll = scene.stages[0];
  EXPECT_EQ(roll.name, "roll");
  EXPECT_EQ(roll.type, "static");
  EXPECT_EQ(roll.loadFactors, (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
  ASSERT_EQ(roll.boundaryConditions.size(), 1u);
  EXPECT_EQ(roll.boundaryConditions[0].node.set, "pipe.start");
  EXPECT_EQ(roll.boundaryConditions[0].node.where, at(text, "node: pipe.start", 6));
  for (bool fixed : roll.boundaryConditions[0].fixed) EXPECT_TRUE(fixed);
  EXPECT_FALSE(roll.boundaryConditions[0].displacement);
  ASSERT_EQ(roll.loads.size(), 1u);
  EXPECT_EQ(roll.loads[0].node.set, "pipe.end");
  EXPECT_TRUE(roll.loads[0].force.isApprox(Eigen::Vector3d(0, 0, -1000)));
  EXPECT_TRUE(roll.loads[0].moment.isZero());
  EXPECT_TRUE(roll.loads[0].follower);

  const StageSpec& lift = scene.stages[1];
  EXPECT_EQ(lift.loadFactors, (std::vector<double>{0.25, 0.5, 1.0}));
  ASSERT_EQ(lift.boundaryConditions.size(), 2u);
  EXPECT_EQ(lift.boundaryConditions[0].fixed,
            (std::array<bool, 6>{true, true, false, false, false, false}));
  EXPECT_FALSE(lift.boundaryConditions[0].displacement);
  const BoundaryConditionSpec& bc = lift.boundaryConditions[1];
  EXPECT_EQ(bc.node.set, "riser.end");
  EXPECT_EQ(bc.fixed, (std::array<bool, 6>{}));
  ASSERT_TRUE(bc.displacement);
  EXPECT_TRUE(bc.displacement->isApprox(Eigen::Vector3d(0, 0, 10)));
  ASSERT_TRUE(bc.rotation);
  EXPECT_DOUBLE_EQ((*bc.rotation)[1], 3.14159);
  EXPECT_TRUE(lift.loads.empty());
}

TEST(SceneReader, SolverAndOutputSettingsAreRead) {
  const std::string text =
      kBase + "solver:\n  linear_solver: " + linearSolverNames().back() +
      "\n  max_iterations: 12\n  relative_update_tolerance: 1e-10\n  residual_tolerance: 1e-3\n"
      "  line_search_fallback: false\n  newton: modified\noutput:\n  csv: false\n";
  const Scene scene = parseScene(text, "test.yaml");
  EXPECT_TRUE(scene.solver.modifiedNewton);
  EXPECT_FALSE(parseScene(kBase, "test.yaml").solver.modifiedNewton);  // full Newton by default
  EXPECT_EQ(scene.solver.linearSolver, linearSolverNames().back());
  EXPECT_EQ(scene.solver.maxIterations, 12);
  EXPECT_DOUBLE_EQ(scene.solver.relativeUpdateTolerance, 1e-10);
  EXPECT_DOUBLE_EQ(scene.solver.residualTolerance, 1e-3);
  EXPECT_FALSE(scene.solver.lineSearchFallback);
  EXPECT_FALSE(scene.output.csv);
  EXPECT_TRUE(scene.output.vtk);
}

TEST(SceneReader, ModuleDefaultsAreFilledIn) {
  const std::string text =
      replaced(kBase, "  gravity:\n", "  gravity:\n  seabed: {stiffness: 1e6}\n");
  const Scene scene = detail::parseSceneWithCatalogue(text, "test.yaml", testCatalogue());
  ASSERT_EQ(scene.modules.size(), 3u);
  EXPECT_EQ(scene.modules[2].first, "seabed");
  const ModuleParameters& p = scene.modules[2].second;
  EXPECT_DOUBLE_EQ(p.number("stiffness"), 1e6);
  EXPECT_DOUBLE_EQ(p.number("friction"), 0.5);
  EXPECT_EQ(p.string("model"), "linear");
  EXPECT_TRUE(p.boolean("active"));
  EXPECT_FALSE(p.has("profile"));  // optional without a default: not set
  EXPECT_FALSE(p.has("tags"));
}

TEST(SceneReader, ModuleParametersOfEveryKindAreRead) {
  const std::string text =
      replaced(kBase, "  gravity:\n",
               "  gravity:\n  seabed:\n    stiffness: 2e5\n    friction: 1\n    model: plastic\n"
               "    active: false\n    profile: [0, 1.5]\n    tags: [a, b]\n");
  const Scene scene = detail::parseSceneWithCatalogue(text, "test.yaml", testCatalogue());
  const ModuleParameters& p = scene.modules[2].second;
  EXPECT_DOUBLE_EQ(p.number("friction"), 1.0);
  EXPECT_EQ(p.string("model"), "plastic");
  EXPECT_FALSE(p.boolean("active"));
  EXPECT_EQ(p.numbers("profile"), (std::vector<double>{0, 1.5}));
  EXPECT_EQ(p.strings("tags"), (std::vector<std::string>{"a", "b"}));
}

TEST(SceneReader, YamlSyntaxErrorGivesItsPosition) {
  const auto problems = problemsOf("title: x\nsections: [1, 2\nlines: 3\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(hasProblem(problems, "test.yaml:3:", true));
  EXPECT_NE(problems[0].find("YAML syntax error"), std::string::npos);

  const auto problems2 = problemsOf("title: a: b\n");
  EXPECT_TRUE(hasProblem(problems2, "test.yaml:1:9: YAML syntax error: illegal map value"));
}

TEST(SceneReader, UnknownKeysSuggestTheClosestValidKey) {
  std::string text = replaced(kBase, "wall_thickness:", "wall_thicknes:");
  text = replaced(text, "    load_steps: 4\n", "    load_step: 4\n");
  text = replaced(text, "        fix: all\n", "        fix: all\n        rotaton: [0, 0, 0]\n");
  text += "outputs:\n  csv: true\n";
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "wall_thicknes:") +
                                       ": sections[0].wall_thicknes: unknown key; did you mean "
                                       "'wall_thickness'?"));
  EXPECT_TRUE(hasProblem(problems, at(text, "load_step:") +
                                       ": stages[0].load_step: unknown key; did you mean "
                                       "'load_steps'?"));
  EXPECT_TRUE(hasProblem(problems, at(text, "rotaton") +
                                       ": stages[0].boundary_conditions[0].rotaton: unknown key; "
                                       "did you mean 'rotation'?"));
  EXPECT_TRUE(hasProblem(problems,
                         at(text, "outputs:") + ": outputs: unknown key; did you mean 'output'?"));
  // The misspelt key is also missing.
  EXPECT_TRUE(hasProblem(problems, at(text, "name: pipe\n    outer", 0) +
                                       ": sections[0].wall_thickness: required key is missing"));
}

TEST(SceneReader, UnknownKeyWithoutResemblanceListsTheValidOnes) {
  const std::string text =
      replaced(kBase, "    density: 7850\n", "    density: 7850\n    colour: red\n");
  EXPECT_TRUE(
      hasProblem(problemsOf(text), at(text, "colour") +
                                       ": sections[0].colour: unknown key (valid keys: name, "
                                       "outer_diameter, wall_thickness, youngs_modulus, "
                                       "poisson_ratio, density, EA, EI, GJ, mass_per_length, contents_density, "
                                       "cable)"));
}

TEST(SceneReader, UnknownModuleSuggestsACatalogueName) {
  std::string text = replaced(kBase, "  gravity:\n", "  gravty:\n  line_lod: {q: [0, 0, 1]}\n");
  text = replaced(text, "  gravity: 9.81\n", "");
  text = replaced(text, "environment:\n", "");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(
      problems, at(text, "gravty") + ": modules.gravty: unknown module; did you mean 'gravity'?"));
  EXPECT_TRUE(hasProblem(
      problems,
      at(text, "line_lod") + ": modules.line_lod: unknown module; did you mean 'line_load'?"));
  const auto unrelated = problemsOf(replaced(kBase, "  beam: {}\n", "  beam: {}\n  wind: {}\n"));
  EXPECT_TRUE(
      hasProblem(unrelated, "test.yaml:19:3: modules.wind: unknown module (known modules: ", true));
}

TEST(SceneReader, ModuleKeyInTheWrongPlaceIsUnknownThere) {
  // q belongs to line_load, not to the top level nor to gravity; gravity (the environment key)
  // does not belong under a section.
  std::string text = kBase + "q: [0, 0, -1]\n";
  text = replaced(text, "  gravity:\n", "  gravity: {q: [0, 0, 1]}\n");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "q: [0, 0, -1]") +
                                       ": q: unknown key; 'q' is a parameter of module 'line_load' "
                                       "(put it under `modules: line_load:`)"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "q: [0, 0, 1]") + ": modules.gravity.q: unknown key", true));
}

TEST(SceneReader, MissingRequiredKeysAreReportedAtTheirParent) {
  std::string text = replaced(kBase, "    youngs_modulus: 207e9\n", "");
  text = replaced(text, "    section: pipe\n", "");
  text = replaced(text, "    elements: 20\n", "");
  text = replaced(text, "      - node: pipe.start\n        fix: all\n", "      - fix: all\n");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "name: pipe\n    outer") +
                                       ": sections[0].youngs_modulus: required key is missing"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "name: pipe\n    start") + ": lines[0].section: required key is missing"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "name: pipe\n    start") + ": lines[0].elements: required key is missing",
      true));
  EXPECT_TRUE(hasProblem(problems, at(text, "fix: all") +
                                       ": stages[0].boundary_conditions[0].node: required key is "
                                       "missing"));

  const std::string noStages = kBase.substr(0, kBase.find("stages:"));
  EXPECT_TRUE(hasProblem(problemsOf(noStages), "test.yaml:1:1: stages: required key is missing"));
  EXPECT_TRUE(hasProblem(problemsOf(""), "test.yaml:1:1: the scene is empty", true));
}

TEST(SceneReader, WrongTypesAreReported) {
  std::string text = replaced(kBase, "youngs_modulus: 207e9", "youngs_modulus: steel");
  text = replaced(text, "density: 7850", "density: \"7850\"");
  text = replaced(text, "start: [0, 0, 0]", "start: [0, 0]");
  text = replaced(text, "elements: 20", "elements: 2.5");
  text = replaced(text, "        fix: all\n", "        fix: all\n        displacement: {x: 1}\n");
  text = replaced(text, "loads:\n      - node: pipe.end\n        force: [0, 0, -1000]\n",
                  "loads: {node: pipe.end}\n");
  text += "output:\n  csv: maybe\n";
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(
      problems,
      at(text, "steel") + ": sections[0].youngs_modulus: must be a number but is 'steel'"));
  EXPECT_TRUE(hasProblem(problems, at(text, "\"7850\"") +
                                       ": sections[0].density: must be a number but is the string "
                                       "\"7850\" (remove the quotes)"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "[0, 0]") + ": lines[0].start: must be a list of 3 numbers [x, y, z] but "
                                     "is a list of 2"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "2.5") + ": lines[0].elements: must be an integer but is 2.5"));
  EXPECT_TRUE(hasProblem(problems, at(text, "{x: 1}") +
                                       ": stages[0].boundary_conditions[0].displacement: must be a "
                                       "list of 3 numbers [x, y, z] but is a map"));
  EXPECT_TRUE(hasProblem(problems, at(text, "{node: pipe.end}") +
                                       ": stages[0].loads: must be a list of loads but is a map"));
  EXPECT_TRUE(hasProblem(problems,
                         at(text, "maybe") + ": output.csv: must be true or false but is 'maybe'"));

  const std::string mapForList =
      replaced(kBase,
               "lines:\n  - name: pipe\n    section: pipe\n    start: [0, 0, 0]\n"
               "    end: [100, 0, 0]\n    elements: 20\n",
               "lines: {name: pipe}\n");
  EXPECT_TRUE(
      hasProblem(problemsOf(mapForList),
                 at(mapForList, "{name: pipe}") + ": lines: must be a list of lines but is a map"));
}

TEST(SceneReader, NonFiniteNumbersAreRejected) {
  std::string text = replaced(kBase, "outer_diameter: 0.32385", "outer_diameter: .inf");
  text = replaced(text, "end: [100, 0, 0]", "end: [100, .nan, 0]");
  text = replaced(text, "force: [0, 0, -1000]", "force: [0, 0, -.inf]");
  text = replaced(text, "gravity: 9.81", "gravity: 1e400");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(
      problems, at(text, ".inf") + ": sections[0].outer_diameter: must be a finite number but is "
                                   ".inf"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, ".nan") + ": lines[0].end[1]: must be a finite number but is .nan"));
  EXPECT_TRUE(hasProblem(problems, at(text, "-.inf") +
                                       ": stages[0].loads[0].force[2]: must be a finite number but "
                                       "is -.inf"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "1e400") + ": environment.gravity: must be a finite number but is 1e400",
      true));
}

TEST(SceneReader, PhysicallyImpossibleValuesAreRejected) {
  std::string text = replaced(kBase, "wall_thickness: 0.0175", "wall_thickness: 0.2");
  text = replaced(text, "youngs_modulus: 207e9", "youngs_modulus: 0");
  text = replaced(text, "poisson_ratio: 0.3", "poisson_ratio: 0.5");
  text = replaced(text, "density: 7850", "density: -1");
  text =
      replaced(text, "    density: -1\n", "    density: -1\n    mass_per_length: -3\n    EI: 0\n");
  text = replaced(text, "gravity: 9.81", "gravity: -9.81");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "0.2") +
                                       ": sections[0].wall_thickness: must be less than "
                                       "outer_diameter/2 (0.1619) but is 0.2"));
  EXPECT_TRUE(hasProblem(problems, at(text, "youngs_modulus: 0", 16) +
                                       ": sections[0].youngs_modulus: must be > 0 but is 0"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "poisson_ratio: 0.5", 15) +
                               ": sections[0].poisson_ratio: must be in [0, 0.5) but is 0.5"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "density: -1", 9) + ": sections[0].density: must be >= 0 but is -1"));
  EXPECT_TRUE(hasProblem(problems, at(text, "mass_per_length: -3", 17) +
                                       ": sections[0].mass_per_length: must be >= 0 but is -3"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "EI: 0", 4) + ": sections[0].EI: must be > 0 but is 0"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "-9.81") + ": environment.gravity: must be > 0 but is -9.81"));
}

TEST(SceneReader, ZeroLengthLinesAndElementsAreRejected) {
  std::string text = replaced(kBase, "end: [100, 0, 0]", "end: [0, 0, 0]");
  EXPECT_TRUE(hasProblem(problemsOf(text),
                         at(text, "end: [0, 0, 0]", 5) +
                             ": lines[0].end: must differ from start (the line would have zero "
                             "length)"));

  text = replaced(kBase, "elements: 20", "element_lengths: [50, 0, 50]");
  EXPECT_TRUE(hasProblem(problemsOf(text), at(text, "0, 50]") +
                                               ": lines[0].element_lengths[1]: must be > 0 (a "
                                               "zero-length element) but is 0"));

  text = replaced(kBase, "elements: 20", "element_lengths: [50, 49.9]");
  EXPECT_TRUE(hasProblem(problemsOf(text), at(text, "[50, 49.9]") +
                                               ": lines[0].element_lengths: element lengths sum to "
                                               "99.9 but the line is |end - start| = 100 long"));
  // Within 1e-9 relative is accepted.
  EXPECT_TRUE(
      problemsOf(replaced(kBase, "elements: 20", "element_lengths: [50, 50.00000001]")).empty());

  text = replaced(kBase, "elements: 20", "elements: 0");
  EXPECT_TRUE(hasProblem(
      problemsOf(text),
      at(text, "elements: 0", 10) + ": lines[0].elements: must be an integer >= 1 but is 0"));

  text = replaced(kBase, "elements: 20", "elements: 1e9");
  EXPECT_TRUE(hasProblem(problemsOf(text),
                         at(text, "1e9") + ": lines[0].elements: must be an integer <= 10000000 "
                                           "but is 1e9"));

  text = replaced(kBase, "elements: 20", "elements: 20\n    element_lengths: [100]");
  EXPECT_TRUE(hasProblem(problemsOf(text),
                         at(text, "[100]") + ": lines[0].element_lengths: give either elements or "
                                             "element_lengths, not both"));
}

TEST(SceneReader, ReferencesAndDuplicateNamesAreChecked) {
  std::string text = replaced(kBase, "    section: pipe\n", "    section: pipes\n");
  text = replaced(text, "    elements: 20\n",
                  "    elements: 20\n  - name: pipe\n    section: tube\n    start: [0, 0, 0]\n"
                  "    end: [0, 0, 1]\n    elements: 1\n  - name: a.b\n    section: pipe\n"
                  "    start: [0, 0, 0]\n    end: [0, 0, 1]\n    elements: 1\n");
  text = replaced(text, "node: pipe.start", "node: pipe.middle");
  text = replaced(text, "node: pipe.end", "node: pip.end");
  text += "  - name: roll\n    boundary_conditions:\n      - node: pipe.all\n        fix: [z]\n";
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "pipes") +
                                       ": lines[0].section: no section is named 'pipes'; did you "
                                       "mean 'pipe'?"));
  EXPECT_TRUE(hasProblem(problems, at(text, "tube") +
                                       ": lines[1].section: no section is named 'tube' (sections: "
                                       "pipe)"));
  EXPECT_TRUE(hasProblem(problems, at(text, "name: pipe\n    section: tube", 6) +
                                       ": lines[1].name: duplicate line name 'pipe' (first used at "
                                       "12:11)"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "a.b") + ": lines[2].name: must not contain '.'", true));
  EXPECT_TRUE(hasProblem(problems,
                         at(text, "pipe.middle") +
                             ": stages[0].boundary_conditions[0].node: node set "
                             "'pipe.middle' does not exist",
                         true));
  EXPECT_TRUE(hasProblem(problems, at(text, "pip.end") +
                                       ": stages[0].loads[0].node: node set 'pip.end' does not "
                                       "exist; did you mean 'pipe.end'? (node sets are "
                                       "<line>.start, <line>.end, <line>.all and <line>.node<k>; lines: pipe)"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "name: roll\n    boundary_conditions:\n      - node: pipe.all", 6) +
                    ": stages[1].name: duplicate stage name 'roll' (first used "
                    "at " +
                    at(text, "name: roll", 6).substr(10) + ")"));
  // pipe.all is a valid node set: no problem about it.
  for (const std::string& p : problems) EXPECT_EQ(p.find("'pipe.all'"), std::string::npos) << p;

  const std::string twoSections =
      replaced(kBase, "lines:\n",
               "  - name: pipe\n    outer_diameter: 1\n    wall_thickness: 0.1\n"
               "    youngs_modulus: 1\n    poisson_ratio: 0\n    density: 0\nlines:\n");
  EXPECT_TRUE(hasProblem(problemsOf(twoSections),
                         "test.yaml:11:11: sections[1].name: duplicate "
                         "section name 'pipe' (first used at 5:11)"));
}

TEST(SceneReader, BoundaryConditionConflictsAndEmptyEntries) {
  std::string text =
      replaced(kBase, "      - node: pipe.start\n        fix: all\n",
               "      - node: pipe.start\n        fix: [x, rz]\n        displacement: [0, 0, 1]\n"
               "        rotation: [0, 0, 1]\n"
               "      - node: pipe.end\n        fix: all\n        rotation: [0, 1, 0]\n"
               "      - node: pipe.all\n"
               "      - node: pipe.end\n        fix: [x, q]\n");
  text = replaced(text, "        force: [0, 0, -1000]\n", "        follower: true\n");
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "displacement: [0, 0, 1]", 14) +
                                       ": stages[0].boundary_conditions[0].displacement: conflicts "
                                       "with fix: x cannot be both held and displaced"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "rotation: [0, 0, 1]", 10) +
                               ": stages[0].boundary_conditions[0].rotation: conflicts with "
                               "fix: rz cannot be both held and rotated"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "rotation: [0, 1, 0]", 10) +
                               ": stages[0].boundary_conditions[1].rotation: conflicts with "
                               "fix: rx, ry, rz cannot be both held and rotated"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "node: pipe.all") +
                               ": stages[0].boundary_conditions[2]: does nothing: give fix, "
                               "displacement, rotation or follow_vessel"));
  EXPECT_TRUE(hasProblem(problems, at(text, "q]") +
                                       ": stages[0].boundary_conditions[3].fix[1]: unknown dof 'q' "
                                       "(dofs: x, y, z, rx, ry, rz)"));
  EXPECT_TRUE(hasProblem(problems, at(text, "node: pipe.end\n        follower") +
                                       ": stages[0].loads[0]: does nothing: give force, moment or "
                                       "both"));
  EXPECT_EQ(problems.size(), 6u);
}

TEST(SceneReader, LoadStepsMustIncreaseToOne) {
  std::string text = replaced(kBase, "load_steps: 4", "load_steps: [0.5, 0.4, 0.9]");
  auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "0.4") +
                                       ": stages[0].load_steps[1]: load factors must increase, but "
                                       "0.4 follows 0.5"));
  EXPECT_TRUE(hasProblem(problems, at(text, "0.9") +
                                       ": stages[0].load_steps[2]: the last load factor must be 1 "
                                       "but is 0.9"));
  text = replaced(kBase, "load_steps: 4", "load_steps: [0, 1.5]");
  problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(
      problems, at(text, "0, 1.5") + ": stages[0].load_steps[0]: must be in (0, 1] but is 0"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "1.5") + ": stages[0].load_steps[1]: must be in (0, 1] but is 1.5"));
  text = replaced(kBase, "load_steps: 4", "load_steps: 0");
  EXPECT_TRUE(hasProblem(
      problemsOf(text),
      at(text, "load_steps: 0", 12) + ": stages[0].load_steps: must be an integer >= 1 but is 0"));
  text = replaced(kBase, "load_steps: 4\n", "type: modal\n");
  EXPECT_TRUE(hasProblem(problemsOf(text), at(text, "modal") +
                                               ": stages[0].type: must be one of: static, dynamic "
                                               "but is 'modal'"));
  // A dynamic stage needs its duration and time step, and takes no load steps.
  text = replaced(kBase, "load_steps: 4\n", "type: dynamic\n    load_steps: 4\n");
  const auto dynamic = problemsOf(text);
  EXPECT_TRUE(hasProblem(dynamic, at(text, "load_steps: 4", 12) +
                                      ": stages[0].load_steps: is a key of static stages; this "
                                      "stage is dynamic"));
  EXPECT_TRUE(std::any_of(dynamic.begin(), dynamic.end(), [](const std::string& p) {
    return p.find(": stages[0].duration: required key is missing") != std::string::npos;
  }));
  // And a static stage takes no time step.
  text = replaced(kBase, "load_steps: 4\n", "load_steps: 4\n    time_step: 0.1\n");
  EXPECT_TRUE(hasProblem(problemsOf(text), at(text, "time_step", 11) +
                                               ": stages[0].time_step: is a key of dynamic stages; "
                                               "this stage is static"));
  // load_steps defaults to one step.
  EXPECT_EQ(
      parseScene(replaced(kBase, "    load_steps: 4\n", ""), "test.yaml").stages[0].loadFactors,
      std::vector<double>{1.0});
}

TEST(SceneReader, UnknownLinearSolverListsTheValidOnes) {
  std::string names;
  for (const std::string& n : linearSolverNames()) names += (names.empty() ? "" : ", ") + n;
  const std::string text = kBase +
                           "solver:\n  linear_solver: mumps\n  max_iterations: 0\n"
                           "  residual_tolerance: -1\n  newton: quasi\n";
  const auto problems = problemsOf(text);
  EXPECT_TRUE(hasProblem(problems, at(text, "mumps") + ": solver.linear_solver: must be one of: " +
                                       names + " but is 'mumps'"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "max_iterations: 0", 16) +
                               ": solver.max_iterations: must be an integer >= 1 but is 0"));
  EXPECT_TRUE(hasProblem(problems, at(text, "residual_tolerance: -1", 20) +
                                       ": solver.residual_tolerance: must be > 0 but is -1"));
  EXPECT_TRUE(hasProblem(problems, at(text, "quasi") +
                                       ": solver.newton: must be one of: full, modified but is 'quasi'"));
}

TEST(SceneReader, ModuleBlocksAreValidatedAgainstTheirParameterSpecs) {
  const std::string text =
      replaced(kBase, "  gravity:\n",
               "  gravity:\n  seabed:\n    stiffness: 0\n    friction: 1.5\n    model: plastc\n"
               "    active: 3\n    profile: [1, -2]\n    tags: x\n  line_load: {q: [1, 2]}\n"
               "  buoyancy: [1]\n");
  const auto problems = problemsOf(text, true);
  EXPECT_TRUE(hasProblem(
      problems, at(text, "stiffness: 0", 11) + ": modules.seabed.stiffness: must be > 0 but is 0"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "1.5") + ": modules.seabed.friction: must be in [0, 1] but is 1.5"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "plastc") + ": modules.seabed.model: must be one of: linear, plastic but "
                                     "is 'plastc'; did you mean 'plastic'?"));
  EXPECT_TRUE(hasProblem(
      problems,
      at(text, "active: 3", 8) + ": modules.seabed.active: must be true or false but is '3'"));
  EXPECT_TRUE(
      hasProblem(problems, at(text, "-2") + ": modules.seabed.profile[1]: must be >= 0 but is -2"));
  EXPECT_TRUE(hasProblem(
      problems,
      at(text, "tags: x", 6) + ": modules.seabed.tags: must be a list of strings but is 'x'"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "[1, 2]") + ": modules.line_load.q: must be a list of 3 numbers [x, y, z] "
                                     "but is a list of 2"));
  EXPECT_TRUE(hasProblem(
      problems, at(text, "[1]\n") + ": modules.buoyancy: must be a map of the module's parameters "
                                    "({} for none) but is a list of 1"));

  const std::string missing =
      replaced(kBase, "  gravity:\n", "  gravity:\n  seabed: {friction: 0}\n");
  EXPECT_TRUE(
      hasProblem(problemsOf(missing, true),
                 at(missing, "{friction") + ": modules.seabed.stiffness: required key is missing"));
  const std::string takesNone = replaced(kBase, "  beam: {}", "  beam: {order: 2}");
  EXPECT_TRUE(hasProblem(problemsOf(takesNone, true),
                         at(takesNone, "order") +
                             ": modules.beam.order: unknown key (module 'beam' "
                             "takes no parameters)"));
}

TEST(SceneReader, EnvironmentKeyWithoutAModuleThatUsesItIsAnError) {
  std::string text =
      replaced(kBase, "  gravity: 9.81\n", "  gravity: 9.81\n  water_density: 1030\n");
  auto problems = problemsOf(text, true);
  EXPECT_TRUE(hasProblem(problems, at(text, "1030") +
                                       ": environment.water_density: is set but no module in "
                                       "`modules:` uses it (modules that do: buoyancy)"));
  EXPECT_EQ(problems.size(), 1u);

  // gravity without the gravity module.
  text = replaced(kBase, "  gravity:\n", "");
  problems = problemsOf(text, true);
  EXPECT_TRUE(hasProblem(problems, at(text, "9.81") +
                                       ": environment.gravity: is set but no module in `modules:` "
                                       "uses it (modules that do: gravity)"));

  // With a module that reads them, the keys are accepted and read.
  text =
      replaced(kBase, "  gravity: 9.81\n",
               "  gravity: 9.81\n  water_density: 1030\n  water_depth: 50\n  surface_level: 2\n");
  text = replaced(text, "  gravity:\n", "  gravity:\n  buoyancy:\n");
  const Scene scene = detail::parseSceneWithCatalogue(text, "test.yaml", testCatalogue());
  EXPECT_DOUBLE_EQ(scene.environment.waterDensity, 1030);
  EXPECT_DOUBLE_EQ(scene.environment.waterDepth, 50);
  EXPECT_DOUBLE_EQ(scene.environment.surfaceLevel, 2);
}

TEST(SceneReader, DuplicateKeysAreReported) {
  const std::string text =
      replaced(kBase, "    density: 7850\n", "    density: 7850\n    density: 10\n");
  EXPECT_TRUE(
      hasProblem(problemsOf(text), at(text, "density: 10") +
                                       ": sections[0].density: duplicate key (first given at "
                                       "10:5; this one is ignored)"));
}

TEST(SceneReader, EveryProblemIsReportedTogetherInFileOrder) {
  std::string text = replaced(kBase, "outer_diameter: 0.32385", "outer_diameter: -1");
  text = replaced(text, "elements: 20", "elements: many");
  text = replaced(text, "fix: all", "fix: everything");
  text = replaced(text, "title: \"Cantilever\"", "titel: \"Cantilever\"");
  try {
    parseScene(text, "test.yaml");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    const std::vector<std::string> expected = {
        at(text, "titel") + ": titel: unknown key; did you mean 'title'?",
        at(text, "-1") + ": sections[0].outer_diameter: must be > 0 but is -1",
        at(text, "many") + ": lines[0].elements: must be an integer but is 'many'",
        at(text, "everything") +
            ": stages[0].boundary_conditions[0].fix: must be \"all\" or a list of dofs from x, y, "
            "z, rx, ry, rz but is 'everything'",
    };
    EXPECT_EQ(e.problems(), expected);
    EXPECT_EQ(std::string(e.what()),
              expected[0] + "\n" + expected[1] + "\n" + expected[2] + "\n" + expected[3]);
  }
}

TEST(SceneReader, MissingFileIsASceneError) {
  EXPECT_THROW(readScene("/nonexistent/scene.yaml"), SceneError);
}

TEST(SceneReader, SuggestionsUseEditDistanceOrPrefix) {
  EXPECT_EQ(detail::editDistance("gravity", "gravtiy"), 1);  // transposition
  EXPECT_EQ(detail::editDistance("abc", "xyz"), 3);
  const std::vector<std::string> keys = {"outer_diameter", "wall_thickness", "EA", "EI"};
  EXPECT_EQ(detail::closestMatch("wall", keys), "wall_thickness");  // prefix
  EXPECT_EQ(detail::closestMatch("ea", keys), "EA");
  EXPECT_EQ(detail::closestMatch("colour", keys), "");
  EXPECT_EQ(detail::closestMatch("x", {"y"}), "");
}

TEST(SceneReader, ReferenceDocumentsEveryKeyAndModule) {
  const std::string reference = sceneReference();
  for (const char* key : {"title",
                          "environment",
                          "gravity",
                          "water_density",
                          "water_depth",
                          "surface_level",
                          "sections",
                          "outer_diameter",
                          "wall_thickness",
                          "youngs_modulus",
                          "poisson_ratio",
                          "density",
                          "EA",
                          "EI",
                          "GJ",
                          "mass_per_length",
                          "lines",
                          "section",
                          "start",
                          "end",
                          "elements",
                          "element_lengths",
                          "modules",
                          "solver",
                          "linear_solver",
                          "max_iterations",
                          "relative_update_tolerance",
                          "residual_tolerance",
                          "line_search_fallback",
                          "newton",
                          "output",
                          "csv",
                          "vtk",
                          "stages",
                          "type",
                          "load_steps",
                          "boundary_conditions",
                          "node",
                          "fix",
                          "displacement",
                          "rotation",
                          "loads",
                          "force",
                          "moment",
                          "follower"})
    EXPECT_NE(reference.find(std::string("  ") + key + " "), std::string::npos) << key;
  for (const std::string& name : linearSolverNames())
    EXPECT_NE(reference.find(name), std::string::npos) << name;
  for (const ModuleInfo& info : moduleCatalogue()) {
    EXPECT_NE(reference.find("\n  " + info.name + "\n"), std::string::npos) << info.name;
    EXPECT_NE(reference.find(info.doc.substr(0, 30)), std::string::npos) << info.name;
    for (const ParameterSpec& spec : info.parameters)
      EXPECT_NE(reference.find("      " + spec.name + " "), std::string::npos) << spec.name;
  }
  const std::string custom = detail::sceneReferenceWithCatalogue(testCatalogue());
  EXPECT_NE(custom.find("friction"), std::string::npos);
  EXPECT_NE(custom.find("default 0.5, >= 0 and <= 1"), std::string::npos);
  EXPECT_NE(custom.find("one of: linear, plastic"), std::string::npos);
  EXPECT_NE(custom.find("Read by: buoyancy"), std::string::npos);
}

}  // namespace
}  // namespace pipelay

namespace pipelay {
namespace {

TEST(SceneReader, FileKeysAreTakenRelativeToTheSceneAndMustExist) {
  const TempDir temp("pipelay_scene");
  const std::filesystem::path& dir = temp.path();
  std::ofstream(dir / "raos.csv") << "# not parsed by the reader\n";
  const std::string scene = (dir / "lay.yaml").string();
  const std::string text = replaced(
      kBase, "  gravity:\n",
      "  gravity:\n  waves: {type: regular, height: 2, period: 8}\n  vessel: {reference: [0, 0, 10], rao_file: raos.csv}\n");
  const Scene parsed = parseScene(text, scene);
  bool found = false;
  for (const auto& [name, parameters] : parsed.modules)
    if (name == "vessel") {
      EXPECT_EQ(parameters.string("rao_file"), (dir / "raos.csv").string());
      found = true;
    }
  EXPECT_TRUE(found);
  try {
    parseScene(replaced(text, "raos.csv", "missing.csv"), scene);
    ADD_FAILURE() << "expected a SceneError";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    const std::string& p = e.problems()[0];
    EXPECT_NE(p.find(scene + ":"), std::string::npos) << p;
    EXPECT_NE(p.find("modules.vessel.rao_file: cannot open file '" + (dir / "missing.csv").string()),
              std::string::npos)
        << p;
  }
}

}  // namespace
}  // namespace pipelay
