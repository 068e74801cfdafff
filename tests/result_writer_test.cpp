// Result files: CSV values read back exactly, the headers are the documented ones, the VTK frames
// are consistent and the output folder guard refuses to clobber results.
#include "io/result_writer.h"

#include <gtest/gtest.h>

#include "test_files.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pipelay {
namespace {

namespace fs = std::filesystem;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double number(std::size_t row, const std::string& name) const {
    const std::string& text = rows.at(row).at(column(name));
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    EXPECT_TRUE(!text.empty() && *end == '\0') << "not a number: '" << text << "'";
    return value;
  }
};

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

Csv readCsv(const fs::path& path) {
  Csv csv;
  std::stringstream stream(fileText(path));
  std::string line;
  if (std::getline(stream, line)) csv.header = splitCsvLine(line);
  while (std::getline(stream, line)) {
    csv.rows.push_back(splitCsvLine(line));
    EXPECT_EQ(csv.rows.back().size(), csv.header.size()) << "row " << csv.rows.size() << " of " << path;
  }
  return csv;
}

int countOccurrences(const std::string& text, const std::string& what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos) return "";
  const std::size_t start = at + key.size();
  return tag.substr(start, tag.find('"', start) - start);
}

// Three nodes along a gently sloping line, turned and moved away from the reference so no value is
// trivially zero; values are chosen with long decimal expansions to exercise the 17 digits.
struct Fixture {
  Model model;
  Configuration configuration;
  ElementResults results;
  std::vector<Vector6d> reactions;

  Fixture() {
    PipeSection section;
    section.name = "pipe";
    model.sections.push_back(section);
    const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 0.0, -0.25).normalized();
    const Eigen::Vector3d t2 = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t3 = direction.cross(t2);
    Eigen::Matrix3d frame;
    frame << direction, t2, t3;
    const Eigen::Quaterniond q0(frame);
    const double lengths[2] = {10.0 / 3.0, 2.0 * std::sqrt(2.0)};
    Eigen::Vector3d x = Eigen::Vector3d(0.1, -0.2, 1.0 / 7.0);
    for (int n = 0; n < 3; ++n) {
      model.referencePosition.push_back(x);
      model.referenceRotation.push_back(q0);
      if (n < 2) x += lengths[n] * direction;
    }
    for (int e = 0; e < 2; ++e) {
      BeamElement element;
      element.node[0] = e;
      element.node[1] = e + 1;
      element.restLength = lengths[e];
      element.line = 0;
      model.elements.push_back(element);
    }
    Line line;
    line.name = "pipe";
    line.firstNode = 0;
    line.lastNode = 2;
    line.firstElement = 0;
    line.elementCount = 2;
    model.lines.push_back(line);
    model.nodeSets["pipe.start"] = {0};
    model.nodeSets["pipe.end"] = {2};
    model.nodeSets["pipe.all"] = {0, 1, 2};

    configuration.position = model.referencePosition;
    configuration.rotation = model.referenceRotation;
    configuration.velocity.assign(3, Vector6d::Zero());
    configuration.acceleration.assign(3, Vector6d::Zero());
    for (int n = 0; n < 3; ++n) {
      configuration.position[n] += Eigen::Vector3d(0.01 * n / 3.0, std::exp(-n - 1.0), -0.3 * n / 7.0);
      const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 3.0 + n).normalized();
      configuration.rotation[n] =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.1 + 0.2 * n, axis)) * model.referenceRotation[n];
    }

    results.values[results.addColumn("wall tension", "N", 2)] = {1.0e6 / 3.0, -2.0e5 / 7.0};
    results.values[results.addColumn("bending moment", "N m", 2)] = {std::sqrt(3.0) * 1e4,
                                                                    -std::acos(-1.0)};

    reactions.assign(3, Vector6d::Zero());
    for (int k = 0; k < 6; ++k) reactions[0](k) = (k + 1) * 1000.0 / 3.0;
    for (int k = 0; k < 6; ++k) reactions[2](k) = -(k + 2) / 11.0;
  }
};

StepRecord makeStep(int step, double loadFactor, bool converged, int iterations) {
  StepRecord record;
  record.step = step;
  record.loadFactor = loadFactor;
  record.converged = converged;
  record.report.converged = converged;
  record.report.initialResidualNorm = 1234.5 / 7.0 * step;
  for (int i = 0; i < iterations; ++i) {
    NewtonIteration it;
    it.residualNorm = record.report.initialResidualNorm * std::pow(0.1, 2 * (i + 1)) / 3.0;
    it.relativeUpdate = std::pow(0.01, i + 1) / 7.0;
    // A modified-Newton log: the second iteration reuses the tangent, the last has its check.
    it.newTangent = i != 1;
    if (i + 1 == iterations) it.reusedTangentUpdate = it.relativeUpdate / 9.0;
    record.report.iterations.push_back(it);
  }
  if (!converged) record.report.failure = "maximum iterations";
  return record;
}

TEST(ResultWriter, CsvFilesRoundTripExactly) {
  TempDir temp("pipelay_result_writer");
  const Fixture f;
  OutputSpec spec;
  spec.csv = true;
  spec.vtk = true;
  prepareOutputDirectory(temp.path().string(), false);
  StageWriter writer(temp.path().string(), 2, "lay", spec);
  EXPECT_EQ(fs::path(writer.directory()), temp.path() / "03_lay");

  const std::vector<StepRecord> steps = {makeStep(1, 0.5, true, 3), makeStep(2, 1.0, false, 2),
                                         makeStep(3, 0.75, true, 4)};
  // First frame at the reference, the last at the deformed configuration: the CSVs show the last.
  Configuration reference = f.configuration;
  reference.position = f.model.referencePosition;
  reference.rotation = f.model.referenceRotation;
  writer.recordStep(steps[0]);
  writer.writeFrame(0.5, f.model, reference, f.results, f.reactions);
  writer.recordStep(steps[1]);
  writer.recordStep(steps[2]);
  writer.writeFrame(0.75, f.model, f.configuration, f.results, f.reactions);
  writer.finish();

  const fs::path stage = writer.directory();
  const Csv nodes = readCsv(stage / "nodes.csv");
  const std::vector<std::string> nodeHeader = {
      "node",  "line",  "arc_length_m", "x_m",    "y_m",    "z_m",    "ux_m",   "uy_m",   "uz_m",
      "rx_rad", "ry_rad", "rz_rad",     "Fx_N",   "Fy_N",   "Fz_N",   "Mx_Nm",  "My_Nm",  "Mz_Nm"};
  EXPECT_EQ(nodes.header, nodeHeader);
  ASSERT_EQ(nodes.rows.size(), 3u);
  const double arcs[3] = {0.0, 10.0 / 3.0, 10.0 / 3.0 + 2.0 * std::sqrt(2.0)};
  for (int n = 0; n < 3; ++n) {
    EXPECT_EQ(nodes.number(n, "node"), n);
    EXPECT_EQ(nodes.number(n, "line"), 0);
    EXPECT_EQ(nodes.number(n, "arc_length_m"), arcs[n]);
    const Eigen::Vector3d x = f.configuration.position[n];
    const Eigen::Vector3d u = x - f.model.referencePosition[n];
    const Eigen::Vector3d r = rotationVector(f.configuration.rotation[n] * f.model.referenceRotation[n].inverse());
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(nodes.number(n, std::string(axes[k]) + "_m"), x(k));
      EXPECT_EQ(nodes.number(n, "u" + std::string(axes[k]) + "_m"), u(k));
      EXPECT_EQ(nodes.number(n, "r" + std::string(axes[k]) + "_rad"), r(k));
      EXPECT_EQ(nodes.number(n, "F" + std::string(axes[k]) + "_N"), f.reactions[n](k));
      EXPECT_EQ(nodes.number(n, "M" + std::string(axes[k]) + "_Nm"), f.reactions[n](3 + k));
    }
    // The rotation vector is the one the fixture applied (to rounding).
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 3.0 + n).normalized();
    EXPECT_NEAR((r - (0.1 + 0.2 * n) * axis).norm(), 0.0, 1e-14);
  }

  const Csv elements = readCsv(stage / "elements.csv");
  const std::vector<std::string> elementHeader = {"element", "line", "node1", "node2",
                                                  "arc_length_mid_m", "wall_tension_N",
                                                  "bending_moment_Nm"};
  EXPECT_EQ(elements.header, elementHeader);
  ASSERT_EQ(elements.rows.size(), 2u);
  for (int e = 0; e < 2; ++e) {
    EXPECT_EQ(elements.number(e, "element"), e);
    EXPECT_EQ(elements.number(e, "line"), 0);
    EXPECT_EQ(elements.number(e, "node1"), e);
    EXPECT_EQ(elements.number(e, "node2"), e + 1);
    EXPECT_EQ(elements.number(e, "arc_length_mid_m"), arcs[e] + 0.5 * f.model.elements[e].restLength);
    EXPECT_EQ(elements.number(e, "wall_tension_N"), f.results.values[0][e]);
    EXPECT_EQ(elements.number(e, "bending_moment_Nm"), f.results.values[1][e]);
  }

  const Csv convergence = readCsv(stage / "convergence.csv");
  const std::vector<std::string> convergenceHeader = {
      "step",          "load_factor",     "converged",   "iteration",
      "residual_norm", "relative_update", "new_tangent", "reused_tangent_update"};
  EXPECT_EQ(convergence.header, convergenceHeader);
  ASSERT_EQ(convergence.rows.size(), 4u + 3u + 5u);  // iteration 0 plus every iteration, per step
  std::size_t row = 0;
  for (const StepRecord& step : steps) {
    for (int i = 0; i <= static_cast<int>(step.report.iterations.size()); ++i, ++row) {
      EXPECT_EQ(convergence.number(row, "step"), step.step);
      EXPECT_EQ(convergence.number(row, "load_factor"), step.loadFactor);
      EXPECT_EQ(convergence.number(row, "converged"), step.converged ? 1 : 0);
      EXPECT_EQ(convergence.number(row, "iteration"), i);
      if (i == 0) {
        EXPECT_EQ(convergence.number(row, "residual_norm"), step.report.initialResidualNorm);
        EXPECT_EQ(convergence.rows[row][convergence.column("relative_update")], "");
        EXPECT_EQ(convergence.rows[row][convergence.column("new_tangent")], "");
      } else {
        const NewtonIteration& it = step.report.iterations[i - 1];
        EXPECT_EQ(convergence.number(row, "residual_norm"), it.residualNorm);
        EXPECT_EQ(convergence.number(row, "relative_update"), it.relativeUpdate);
        EXPECT_EQ(convergence.number(row, "new_tangent"), it.newTangent ? 1 : 0);
        if (std::isfinite(it.reusedTangentUpdate))
          EXPECT_EQ(convergence.number(row, "reused_tangent_update"), it.reusedTangentUpdate);
        else
          EXPECT_EQ(convergence.rows[row][convergence.column("reused_tangent_update")], "");
      }
    }
  }

  // No temporary file is left behind.
  for (const auto& entry : fs::recursive_directory_iterator(stage)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }
}

TEST(ResultWriter, VtuFramesAreConsistentAndPvdListsThem) {
  TempDir temp("pipelay_result_writer");
  const Fixture f;
  OutputSpec spec;
  StageWriter writer(temp.path().string(), 0, "install", spec);
  const double loadFactors[3] = {0.25, 0.5, 1.0};
  for (int s = 0; s < 3; ++s) {
    writer.recordStep(makeStep(s + 1, loadFactors[s], true, 2));
    writer.writeFrame(loadFactors[s], f.model, f.configuration, f.results, f.reactions);
  }
  writer.finish();
  const fs::path stage = writer.directory();
  EXPECT_EQ(stage.filename(), "01_install");

  const std::string vtu = fileText(stage / "frames" / "step_0003.vtu");
  EXPECT_NE(vtu.find("<VTKFile type=\"UnstructuredGrid\""), std::string::npos);
  EXPECT_NE(vtu.find("NumberOfPoints=\"3\" NumberOfCells=\"2\""), std::string::npos);
  EXPECT_EQ(countOccurrences(vtu, "<DataArray"), countOccurrences(vtu, "</DataArray>"));
  EXPECT_EQ(countOccurrences(vtu, "<Piece"), 1);
  EXPECT_NE(vtu.rfind("</VTKFile>"), std::string::npos);

  // Every DataArray holds tuples x components values, tuples = points or cells by section.
  std::vector<std::string> names;
  const std::size_t pointData = vtu.find("<PointData"), cellData = vtu.find("<CellData");
  const std::size_t points = vtu.find("<Points>"), cells = vtu.find("<Cells>");
  ASSERT_TRUE(pointData != std::string::npos && cellData != std::string::npos &&
              points != std::string::npos && cells != std::string::npos);
  for (std::size_t at = vtu.find("<DataArray"); at != std::string::npos;
       at = vtu.find("<DataArray", at + 1)) {
    const std::size_t tagEnd = vtu.find('>', at);
    const std::string tag = vtu.substr(at, tagEnd - at);
    const std::size_t close = vtu.find("</DataArray>", tagEnd);
    std::stringstream body(vtu.substr(tagEnd + 1, close - tagEnd - 1));
    std::vector<double> values;
    for (double v; body >> v;) values.push_back(v);
    EXPECT_TRUE(body.eof()) << "unparsable values in " << tag;
    const std::string name = attribute(tag, "Name");
    names.push_back(name);
    const std::string componentText = attribute(tag, "NumberOfComponents");
    const int components = componentText.empty() ? 1 : std::stoi(componentText);
    std::size_t expected = 0;
    if (at > cells) {
      expected = name == "connectivity" ? 4 : 2;
    } else if (at > points) {
      expected = 3 * 3;
      EXPECT_EQ(components, 3);
    } else if (at > cellData) {
      expected = 2 * components;
    } else {
      expected = 3 * components;
    }
    EXPECT_EQ(values.size(), expected) << name;
    if (name == "displacement") {
      for (int n = 0; n < 3; ++n) {
        for (int k = 0; k < 3; ++k) {
          EXPECT_EQ(values[3 * n + k], f.configuration.position[n](k) - f.model.referencePosition[n](k));
        }
      }
    }
    if (name == "t3") {
      const Eigen::Matrix3d R = f.configuration.rotation[1].normalized().toRotationMatrix();
      for (int k = 0; k < 3; ++k) EXPECT_EQ(values[3 + k], R(k, 2));
    }
    if (name == "wall_tension") {
      EXPECT_EQ(values[0], f.results.values[0][0]);
      EXPECT_EQ(values[1], f.results.values[0][1]);
    }
    if (name == "connectivity") {
      EXPECT_EQ(values, (std::vector<double>{0, 1, 1, 2}));
    }
    if (name == "types") {
      EXPECT_EQ(values, (std::vector<double>{3, 3}));
    }
    if (name == "offsets") {
      EXPECT_EQ(values, (std::vector<double>{2, 4}));
    }
  }
  for (const char* required : {"displacement", "rotation_vector", "t2", "t3", "reaction_force",
                               "reaction_moment", "wall_tension", "bending_moment", "element",
                               "connectivity", "offsets", "types"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }

  const std::string pvd = fileText(stage / "install.pvd");
  EXPECT_NE(pvd.find("<VTKFile type=\"Collection\""), std::string::npos);
  EXPECT_EQ(countOccurrences(pvd, "<DataSet "), 3);
  for (int s = 0; s < 3; ++s) {
    char file[32];
    std::snprintf(file, sizeof(file), "frames/step_%04d.vtu", s + 1);
    EXPECT_NE(pvd.find(std::string("file=\"") + file + "\""), std::string::npos) << file;
    EXPECT_TRUE(fs::exists(stage / file)) << file;
    std::ostringstream timestep;
    timestep << "timestep=\"" << loadFactors[s] << "\"";
    EXPECT_NE(pvd.find(timestep.str()), std::string::npos) << timestep.str();
  }
}

TEST(ResultWriter, CsvOffStillWritesConvergenceAndVtkOffWritesNoFrames) {
  TempDir temp("pipelay_result_writer");
  const Fixture f;
  OutputSpec spec;
  spec.csv = false;
  spec.vtk = false;
  StageWriter writer(temp.path().string(), 9, "tow", spec);
  writer.recordStep(makeStep(1, 1.0, true, 1));
  writer.writeFrame(1.0, f.model, f.configuration, f.results, f.reactions);
  writer.finish();
  const fs::path stage = temp.path() / "10_tow";
  EXPECT_EQ(fs::path(writer.directory()), stage);
  EXPECT_TRUE(fs::exists(stage / "convergence.csv"));
  EXPECT_EQ(readCsv(stage / "convergence.csv").rows.size(), 2u);
  EXPECT_FALSE(fs::exists(stage / "nodes.csv"));
  EXPECT_FALSE(fs::exists(stage / "elements.csv"));
  EXPECT_FALSE(fs::exists(stage / "frames"));
  EXPECT_FALSE(fs::exists(stage / "tow.pvd"));
}

// history.csv when the figures change within a stage (a line touching down for the first time
// brings its seabed figures, one lifting off takes them away): every column any row had, in the
// order they came, and each row's absent ones empty; a stage whose first rows have no columns at
// all still gets a well-formed file.
TEST(ResultWriter, HistoryColumnsThatComeAndGoStayInTheirColumns) {
  TempDir temp("pipelay_result_writer");
  StageWriter writer(temp.path().string(), 0, "lay", OutputSpec{});
  EXPECT_FALSE(writer.hasHistoryColumns());
  writer.setHistoryColumns({});
  EXPECT_TRUE(writer.hasHistoryColumns());
  writer.recordHistory(0.1, {});
  writer.setHistoryColumns({"a", "b"});
  writer.recordHistory(0.2, {1.5, 2.5});
  writer.setHistoryColumns({"c", "a"});
  writer.recordHistory(0.3, {3.5, 4.5});
  EXPECT_THROW(writer.recordHistory(0.4, {1.0}), std::logic_error);  // two columns now
  writer.setHistoryColumns({"b"});
  writer.recordHistory(0.4, {5.5});
  writer.finish();
  std::ifstream in(temp.path() / "01_lay" / "history.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "time_s,a,b,c\n"
            "0.1,,,\n"
            "0.2,1.5,2.5,\n"
            "0.3,4.5,,3.5\n"
            "0.4,,5.5,\n");
}

// The rows are formatted on the background thread a batch at a time: across batches (and a
// column that comes in the middle of one) every row keeps its place and its columns.
TEST(ResultWriter, RowsOfManyStepsKeepTheirOrderAcrossBatches) {
  TempDir temp("pipelay_result_writer");
  StageWriter writer(temp.path().string(), 0, "lay", OutputSpec{});
  const int steps = 150;  // two whole batches of 64 and part of a third
  writer.setHistoryColumns({"a"});
  for (int s = 1; s <= steps; ++s) {
    writer.recordStep(makeStep(s, s / 8.0, true, 1 + s % 3));
    if (s == 100) writer.setHistoryColumns({"b", "a"});  // in the second batch
    if (s < 100)
      writer.recordHistory(s, {s / 3.0});
    else
      writer.recordHistory(s, {-s / 7.0, s / 3.0});
  }
  writer.finish();
  const fs::path stage = temp.path() / "01_lay";
  const Csv history = readCsv(stage / "history.csv");
  ASSERT_EQ(history.rows.size(), static_cast<size_t>(steps));
  for (int s = 1; s <= steps; ++s) {
    EXPECT_EQ(history.number(s - 1, "time_s"), s);
    EXPECT_EQ(history.number(s - 1, "a"), s / 3.0);
    if (s < 100)
      EXPECT_EQ(history.rows[s - 1][history.column("b")], "");
    else
      EXPECT_EQ(history.number(s - 1, "b"), -s / 7.0);
  }
  const Csv convergence = readCsv(stage / "convergence.csv");
  size_t row = 0;
  for (int s = 1; s <= steps; ++s)
    for (int i = 0; i <= 1 + s % 3; ++i, ++row) {
      ASSERT_LT(row, convergence.rows.size());
      EXPECT_EQ(convergence.number(row, "step"), s);
      EXPECT_EQ(convergence.number(row, "iteration"), i);
    }
  EXPECT_EQ(row, convergence.rows.size());
}

TEST(ResultWriter, MismatchedElementColumnIsRejected) {
  TempDir temp("pipelay_result_writer");
  Fixture f;
  f.results.values[f.results.addColumn("strain", "-", 1)] = {1.0};
  StageWriter writer(temp.path().string(), 0, "s", OutputSpec{});
  EXPECT_THROW(writer.writeFrame(1.0, f.model, f.configuration, f.results, f.reactions),
               std::runtime_error);
}

TEST(ResultWriter, PrepareOutputDirectoryGuardsExistingResults) {
  TempDir temp("pipelay_result_writer");
  const fs::path fresh = temp.path() / "a" / "b";
  EXPECT_NO_THROW(prepareOutputDirectory(fresh.string(), false));
  EXPECT_TRUE(fs::is_directory(fresh));
  EXPECT_NO_THROW(prepareOutputDirectory(fresh.string(), false));  // empty: fine

  std::ofstream(fresh / "old.txt") << "old";
  try {
    prepareOutputDirectory(fresh.string(), false);
    ADD_FAILURE() << "a non-empty folder was accepted without overwrite";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(fresh.string()), std::string::npos) << message;
    EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
  }
  EXPECT_NO_THROW(prepareOutputDirectory(fresh.string(), true));
  EXPECT_TRUE(fs::exists(fresh / "old.txt"));  // overwrite replaces files, it does not wipe the folder

  std::ofstream(temp.path() / "file") << "x";
  EXPECT_THROW(prepareOutputDirectory((temp.path() / "file").string(), true), std::runtime_error);
}

TEST(ResultWriter, OverwriteReplacesStaleFramesOfTheStage) {
  TempDir temp("pipelay_result_writer");
  const Fixture f;
  {
    StageWriter writer(temp.path().string(), 0, "lay", OutputSpec{});
    for (int s = 0; s < 3; ++s) writer.writeFrame(0.1 * (s + 1), f.model, f.configuration, f.results, f.reactions);
    writer.finish();
  }
  prepareOutputDirectory(temp.path().string(), true);
  StageWriter writer(temp.path().string(), 0, "lay", OutputSpec{});
  writer.writeFrame(1.0, f.model, f.configuration, f.results, f.reactions);
  writer.finish();
  const fs::path frames = temp.path() / "01_lay" / "frames";
  EXPECT_TRUE(fs::exists(frames / "step_0001.vtu"));
  EXPECT_FALSE(fs::exists(frames / "step_0002.vtu"));
  EXPECT_FALSE(fs::exists(frames / "step_0003.vtu"));
  EXPECT_EQ(countOccurrences(fileText(temp.path() / "01_lay" / "lay.pvd"), "<DataSet "), 1);
}

}  // namespace
}  // namespace pipelay
