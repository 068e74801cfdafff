// Result files of one stage: CSV tables of the final state, the Newton convergence log and VTK
// frames for ParaView. Every file is written under a temporary name and renamed into place, so a
// crash or a full disk never leaves a half-written file under the real name.
#include "io/result_writer.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

namespace pipelay {

namespace fs = std::filesystem;

namespace {

// Shortest decimal text that reads back to exactly the same double (locale independent).
void appendNumber(std::string& out, long long value);

void appendNumber(std::string& out, double value) {
  // Whole numbers print as integers (100000, not the shorter 1e+05); exact up to 2^53.
  if (std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 1e15 && value != 0.0) {
    appendNumber(out, static_cast<long long>(value));
    return;
  }
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

void appendNumber(std::string& out, long long value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

void appendNumber(std::string& out, int value) { appendNumber(out, static_cast<long long>(value)); }

// Writes the pieces, one after the other, to path through path + ".tmp" and a rename: a long
// stage's history and log go out as they were kept, without first being copied into one string
// (at 1800 steps that copy, 0.7 MB grown row by row, cost 3-4 % of the time stepping).
void writeFileAtomically(const fs::path& path, const std::vector<std::string_view>& pieces) {
  fs::path temporary = path;
  temporary += ".tmp";
  {
    std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
    if (!stream) {
      throw std::runtime_error("cannot create '" + temporary.string() + "': " + std::generic_category().message(errno));
    }
    for (const std::string_view piece : pieces)
      stream.write(piece.data(), static_cast<std::streamsize>(piece.size()));
    stream.flush();
    if (!stream) {
      const std::string reason = std::generic_category().message(errno);
      stream.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw std::runtime_error("cannot write '" + path.string() + "': " + reason);
    }
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::runtime_error("cannot write '" + path.string() + "': " + error.message());
  }
}

void writeFileAtomically(const fs::path& path, const std::string& text) {
  writeFileAtomically(path, std::vector<std::string_view>{text});
}

// Column name as the files spell it: spaces (and commas, which would break a CSV) become '_'.
std::string columnName(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (c == ' ' || c == ',' || c == '\t') c = '_';
  }
  return out;
}

// CSV header of an element result column: name_unit, e.g. "wall_tension_N", "bending_moment_Nm"
// (spaces dropped inside the unit, as in nodes.csv's Mx_Nm); dimensionless units ("", "-", "1")
// add nothing.
std::string csvColumnName(const std::string& name, const std::string& unit) {
  std::string out = columnName(name);
  std::string u;
  for (char c : unit) {
    if (c == ' ' || c == '\t') continue;
    u += (c == ',') ? '_' : c;
  }
  if (!u.empty() && u != "-" && u != "1") out += "_" + u;
  return out;
}

std::string xmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Line index of every node and element, from the model's line ranges (-1 outside every line;
// elements fall back on their own line field).
std::vector<int> nodeLines(const Model& model) {
  std::vector<int> line(model.nodeCount(), -1);
  for (int l = 0; l < static_cast<int>(model.lines.size()); ++l) {
    for (int n = model.lines[l].firstNode; n <= model.lines[l].lastNode; ++n) {
      if (n >= 0 && n < model.nodeCount()) line[n] = l;
    }
  }
  return line;
}

std::vector<int> elementLines(const Model& model) {
  std::vector<int> line(model.elementCount(), -1);
  for (int e = 0; e < model.elementCount(); ++e) line[e] = model.elements[e].line;
  for (int l = 0; l < static_cast<int>(model.lines.size()); ++l) {
    const Line& ln = model.lines[l];
    for (int e = ln.firstElement; e < ln.firstElement + ln.elementCount; ++e) {
      if (e >= 0 && e < model.elementCount()) line[e] = l;
    }
  }
  return line;
}

double restLength(const Model& model, int e) {
  const BeamElement& element = model.elements[e];
  if (element.restLength > 0) return element.restLength;
  return (model.referencePosition[element.node[1]] - model.referencePosition[element.node[0]]).norm();
}

// Arc length of every node along its line, from the line's first node, over reference rest lengths.
std::vector<double> nodeArcLengths(const Model& model) {
  std::vector<double> arc(model.nodeCount(), 0.0);
  for (const Line& ln : model.lines) {
    if (ln.firstNode >= 0 && ln.firstNode < model.nodeCount()) arc[ln.firstNode] = 0.0;
    for (int e = ln.firstElement; e < ln.firstElement + ln.elementCount; ++e) {
      if (e < 0 || e >= model.elementCount()) continue;
      const BeamElement& element = model.elements[e];
      arc[element.node[1]] = arc[element.node[0]] + restLength(model, e);
    }
  }
  return arc;
}

// Relative rotation of a node from its reference triad, as a rotation vector.
Eigen::Vector3d nodeRotationVector(const Model& model, const Configuration& configuration, int n) {
  const Eigen::Quaterniond q0 = n < static_cast<int>(model.referenceRotation.size())
                                    ? model.referenceRotation[n]
                                    : Eigen::Quaterniond::Identity();
  return rotationVector(configuration.rotation[n] * q0.inverse());
}

void checkFrame(const Model& model, const Configuration& configuration,
                const ElementResults& elementResults, const std::vector<Vector6d>& reactions) {
  if (configuration.nodeCount() != model.nodeCount() ||
      static_cast<int>(configuration.rotation.size()) != model.nodeCount()) {
    throw std::runtime_error("result output: the configuration has " +
                             std::to_string(configuration.nodeCount()) + " nodes, the model " +
                             std::to_string(model.nodeCount()));
  }
  if (!reactions.empty() && static_cast<int>(reactions.size()) != model.nodeCount()) {
    throw std::runtime_error("result output: " + std::to_string(reactions.size()) +
                             " nodal reactions for " + std::to_string(model.nodeCount()) + " nodes");
  }
  if (elementResults.names.size() != elementResults.values.size() ||
      elementResults.units.size() != elementResults.values.size()) {
    throw std::runtime_error("result output: element result names, units and columns differ in number");
  }
  for (std::size_t c = 0; c < elementResults.values.size(); ++c) {
    if (static_cast<int>(elementResults.values[c].size()) != model.elementCount()) {
      throw std::runtime_error("result output: element result column '" + elementResults.names[c] +
                               "' has " + std::to_string(elementResults.values[c].size()) +
                               " values for " + std::to_string(model.elementCount()) + " elements");
    }
  }
}

// One ASCII DataArray of Float64 vectors (components per tuple).
template <typename Get>
void appendFloatArray(std::string& out, const std::string& name, int components, int tuples, Get get) {
  out += "        <DataArray type=\"Float64\" Name=\"" + xmlEscape(name) + "\"";
  if (components != 1) out += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  out += " format=\"ascii\">\n";
  for (int i = 0; i < tuples; ++i) {
    out += "          ";
    for (int k = 0; k < components; ++k) {
      if (k) out += ' ';
      appendNumber(out, static_cast<double>(get(i, k)));
    }
    out += '\n';
  }
  out += "        </DataArray>\n";
}

std::string vtuText(const Model& model, const Configuration& configuration,
                    const ElementResults& elementResults, const std::vector<Vector6d>& reactions) {
  const int nodes = model.nodeCount();
  const int elements = model.elementCount();
  std::vector<Eigen::Vector3d> rotation(nodes);
  std::vector<Eigen::Matrix3d> triad(nodes);
  for (int n = 0; n < nodes; ++n) {
    rotation[n] = nodeRotationVector(model, configuration, n);
    triad[n] = configuration.rotation[n].normalized().toRotationMatrix();
  }
  auto reaction = [&](int n, int k) { return reactions.empty() ? 0.0 : reactions[n](k); };
  const std::vector<int> lineOf = elementLines(model);

  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <UnstructuredGrid>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(nodes) + "\" NumberOfCells=\"" +
         std::to_string(elements) + "\">\n";

  out += "      <PointData Vectors=\"displacement\">\n";
  appendFloatArray(out, "displacement", 3, nodes, [&](int n, int k) {
    return configuration.position[n](k) - model.referencePosition[n](k);
  });
  appendFloatArray(out, "rotation_vector", 3, nodes, [&](int n, int k) { return rotation[n](k); });
  appendFloatArray(out, "t2", 3, nodes, [&](int n, int k) { return triad[n](k, 1); });
  appendFloatArray(out, "t3", 3, nodes, [&](int n, int k) { return triad[n](k, 2); });
  appendFloatArray(out, "reaction_force", 3, nodes, [&](int n, int k) { return reaction(n, k); });
  appendFloatArray(out, "reaction_moment", 3, nodes, [&](int n, int k) { return reaction(n, 3 + k); });
  out += "      </PointData>\n";

  out += "      <CellData>\n";
  for (std::size_t c = 0; c < elementResults.values.size(); ++c) {
    const std::vector<double>& column = elementResults.values[c];
    appendFloatArray(out, columnName(elementResults.names[c]), 1, elements,
                     [&](int e, int) { return column[e]; });
  }
  out += "        <DataArray type=\"Int32\" Name=\"element\" format=\"ascii\">\n";
  for (int e = 0; e < elements; ++e) {
    out += "          ";
    appendNumber(out, e);
    out += '\n';
  }
  out += "        </DataArray>\n";
  out += "        <DataArray type=\"Int32\" Name=\"line\" format=\"ascii\">\n";
  for (int e = 0; e < elements; ++e) {
    out += "          ";
    appendNumber(out, lineOf[e]);
    out += '\n';
  }
  out += "        </DataArray>\n";
  out += "      </CellData>\n";

  out += "      <Points>\n";
  appendFloatArray(out, "position", 3, nodes,
                   [&](int n, int k) { return configuration.position[n](k); });
  out += "      </Points>\n";

  out += "      <Cells>\n";
  out += "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int e = 0; e < elements; ++e) {
    out += "          ";
    appendNumber(out, model.elements[e].node[0]);
    out += ' ';
    appendNumber(out, model.elements[e].node[1]);
    out += '\n';
  }
  out += "        </DataArray>\n";
  out += "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (int e = 0; e < elements; ++e) {
    out += "          ";
    appendNumber(out, 2 * (e + 1));
    out += '\n';
  }
  out += "        </DataArray>\n";
  out += "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int e = 0; e < elements; ++e) out += "          3\n";  // VTK_LINE
  out += "        </DataArray>\n";
  out += "      </Cells>\n";

  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "</VTKFile>\n";
  return out;
}

std::string stageFolderName(int stageIndex, const std::string& stageName) {
  char prefix[32];
  std::snprintf(prefix, sizeof(prefix), "%02d_", stageIndex + 1);
  return prefix + stageName;
}

}  // namespace

void prepareOutputDirectory(const std::string& directory, bool overwrite) {
  const fs::path path(directory);
  std::error_code error;
  if (fs::exists(path, error)) {
    if (!fs::is_directory(path, error)) {
      throw std::runtime_error("output folder '" + directory + "' exists and is not a folder");
    }
    if (!overwrite && !fs::is_empty(path, error)) {
      throw std::runtime_error("output folder '" + directory +
                               "' already holds results; pass --overwrite to replace them, or "
                               "choose another folder with -o");
    }
    // With overwrite the folder stays; each StageWriter clears the files it is about to rewrite.
    return;
  }
  fs::create_directories(path, error);
  if (error) {
    throw std::runtime_error("cannot create output folder '" + directory + "': " + error.message());
  }
}

StageWriter::StageWriter(const std::string& outputDirectory, int stageIndex,
                         const std::string& stageName, const OutputSpec& spec)
    : directory_((fs::path(outputDirectory) / stageFolderName(stageIndex, stageName)).string()),
      stageName_(stageName),
      spec_(spec) {
  const fs::path stage(directory_);
  std::error_code error;
  fs::create_directories(stage, error);
  if (error) {
    throw std::runtime_error("cannot create stage folder '" + directory_ + "': " + error.message());
  }
  // Files an earlier run (accepted with --overwrite) left under this stage's names would mix with
  // this run's results: remove them now, so the folder only ever holds this run's output.
  for (const char* name : {"nodes.csv", "elements.csv", "convergence.csv", "history.csv"}) {
    fs::remove(stage / name, error);
  }
  fs::remove(stage / (stageName_ + ".pvd"), error);
  const fs::path frames = stage / "frames";
  if (fs::is_directory(frames, error)) {
    for (const auto& entry : fs::directory_iterator(frames, error)) {
      const std::string file = entry.path().filename().string();
      if (file.rfind("step_", 0) == 0 && entry.path().extension() == ".vtu") {
        std::error_code ignored;
        fs::remove(entry.path(), ignored);
      }
    }
  }
  if (spec_.vtk) {
    fs::create_directories(frames, error);
    if (error) {
      throw std::runtime_error("cannot create frame folder '" + frames.string() +
                               "': " + error.message());
    }
  }
}

void StageWriter::writeFrame(double loadFactor, const Model& model, const Configuration& configuration,
                             const ElementResults& elementResults,
                             const std::vector<Vector6d>& reactions) {
  checkFrame(model, configuration, elementResults, reactions);
  model_ = &model;
  // One copy of the state, for the frame's job and for the CSV files at the end.
  std::shared_ptr<Frame> frame;
  for (const std::shared_ptr<Frame>& f : framePool_)
    if (f->written.load(std::memory_order_acquire)) {  // its job's reads happened before this
      frame = f;
      break;
    }
  if (!frame) frame = framePool_.emplace_back(std::make_shared<Frame>());
  frame->configuration = configuration;
  frame->elements = elementResults;
  frame->reactions = reactions;
  last_ = frame;
  if (!spec_.vtk) return;
  frame->written.store(false, std::memory_order_relaxed);  // the job's hand-over publishes it

  char name[48];
  std::snprintf(name, sizeof(name), "step_%04d.vtu", static_cast<int>(frames_.size()) + 1);
  const std::string relative = std::string("frames/") + name;
  // Formatted and written on the background thread, from the job's own copy of the state (the
  // model's nodes, connectivity and lines, which the file shows, do not change during a run).
  const fs::path path = fs::path(directory_) / "frames" / name;
  background_.submit([path, &model, frame = last_] {
    writeFileAtomically(path,
                        vtuText(model, frame->configuration, frame->elements, frame->reactions));
    frame->written.store(true, std::memory_order_release);
  });
  frames_.emplace_back(loadFactor, relative);
}

void StageWriter::recordStep(const StepRecord& record) {
  // Room for a batch at once: grown from empty after every hand-over, the vector was reallocated
  // six times per batch.
  if (pendingSteps_.empty()) pendingSteps_.reserve(kBatch);
  pendingSteps_.push_back(record);
  if (pendingSteps_.size() == kBatch) formatPendingSteps();
}

void StageWriter::formatPendingSteps() {
  if (pendingSteps_.empty()) return;
  background_.submit([this, records = std::exchange(pendingSteps_, {})] {
    std::string& out = convergenceRows_;
    for (const StepRecord& record : records) {
      auto row = [&](int iteration, double residual, const NewtonIteration* it) {
        appendNumber(out, record.step);
        out += ',';
        appendNumber(out, record.loadFactor);
        out += record.converged ? ",1," : ",0,";
        appendNumber(out, iteration);
        out += ',';
        appendNumber(out, residual);
        out += ',';
        if (it) {
          appendNumber(out, it->relativeUpdate);
          out += it->newTangent ? ",1," : ",0,";
          if (std::isfinite(it->reusedTangentUpdate)) appendNumber(out, it->reusedTangentUpdate);
        } else {
          out += ",,";
        }
        out += '\n';
      };
      row(0, record.report.initialResidualNorm, nullptr);
      for (std::size_t i = 0; i < record.report.iterations.size(); ++i)
        row(static_cast<int>(i) + 1, record.report.iterations[i].residualNorm,
            &record.report.iterations[i]);
    }
  });
}

void StageWriter::setHistoryColumns(const std::vector<std::string>& names) {
  historyStarted_ = true;
  for (const std::string& name : names)
    if (std::find(historyNames_.begin(), historyNames_.end(), name) == historyNames_.end())
      historyNames_.push_back(name);
  historyValueOf_.assign(historyNames_.size(), -1);
  for (size_t i = 0; i < names.size(); ++i) {
    const auto column = std::find(historyNames_.begin(), historyNames_.end(), names[i]);
    historyValueOf_[column - historyNames_.begin()] = static_cast<int>(i);
  }
  historyValues_ = names.size();
}

void StageWriter::recordHistory(double time, const std::vector<double>& values) {
  if (!historyStarted_ || values.size() != historyValues_)
    throw std::logic_error("StageWriter::recordHistory: " + std::to_string(values.size()) +
                           " values for " + std::to_string(historyValues_) + " columns");
  if (pendingHistory_.empty()) pendingHistory_.reserve(kBatch);  // as recordStep
  pendingHistory_.push_back({time, values, historyValueOf_});
  if (pendingHistory_.size() == kBatch) formatPendingHistory();
}

void StageWriter::formatPendingHistory() {
  if (pendingHistory_.empty()) return;
  background_.submit([this, rows = std::exchange(pendingHistory_, {})] {
    for (const HistoryRow& row : rows) {
      if (historyRuns_.empty() || historyRuns_.back().columns != row.valueOf.size())
        historyRuns_.push_back({row.valueOf.size(), {}});
      std::string& text = historyRuns_.back().rows;
      appendNumber(text, row.time);
      for (const int i : row.valueOf) {
        text += ',';
        if (i >= 0) appendNumber(text, row.values[i]);  // a column this row does not have: empty
      }
      text += '\n';
    }
  });
}

void StageWriter::finish() {
  formatPendingSteps();
  formatPendingHistory();
  background_.wait();  // the rows, the frames the .pvd lists, and any error writing them
  const fs::path stage(directory_);

  if (historyStarted_) {  // history.csv: one row per time step
    std::string header = "time_s";
    for (const std::string& name : historyNames_) header += "," + name;
    header += '\n';
    std::vector<std::string_view> pieces{header};
    // The runs of rows recorded before the last columns came get those columns, empty.
    std::vector<std::string> padded;
    padded.reserve(historyRuns_.size());  // no reallocation: pieces point into these strings
    for (const HistoryRun& run : historyRuns_) {
      const size_t missing = historyNames_.size() - run.columns;
      if (missing == 0) {
        pieces.push_back(run.rows);
        continue;
      }
      std::string& text = padded.emplace_back();
      for (size_t begin = 0, end; begin < run.rows.size(); begin = end + 1) {
        end = run.rows.find('\n', begin);
        text.append(run.rows, begin, end - begin);
        text.append(missing, ',');
        text += '\n';
      }
      pieces.push_back(text);
    }
    writeFileAtomically(stage / "history.csv", pieces);
  }

  // convergence.csv: always, it is the log of the solve. new_tangent and reused_tangent_update
  // (blank when not computed) tell a modified-Newton solve's iterations apart (NewtonIteration).
  {
    writeFileAtomically(stage / "convergence.csv",
                        {"step,load_factor,converged,iteration,residual_norm,relative_update,"
                         "new_tangent,reused_tangent_update\n",
                         convergenceRows_});
  }

  if (spec_.csv && model_) {
    const Model& model = *model_;
    const std::vector<int> nodeLine = nodeLines(model);
    const std::vector<int> elementLine = elementLines(model);
    const std::vector<double> arc = nodeArcLengths(model);

    std::string out =
        "node,line,arc_length_m,x_m,y_m,z_m,ux_m,uy_m,uz_m,rx_rad,ry_rad,rz_rad,"
        "Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm\n";
    for (int n = 0; n < model.nodeCount(); ++n) {
      appendNumber(out, n);
      out += ',';
      appendNumber(out, nodeLine[n]);
      out += ',';
      appendNumber(out, arc[n]);
      const Eigen::Vector3d& x = last_->configuration.position[n];
      const Eigen::Vector3d u = x - model.referencePosition[n];
      const Eigen::Vector3d r = nodeRotationVector(model, last_->configuration, n);
      for (int k = 0; k < 3; ++k) { out += ','; appendNumber(out, x(k)); }
      for (int k = 0; k < 3; ++k) { out += ','; appendNumber(out, u(k)); }
      for (int k = 0; k < 3; ++k) { out += ','; appendNumber(out, r(k)); }
      for (int k = 0; k < 6; ++k) {
        out += ',';
        appendNumber(out, last_->reactions.empty() ? 0.0 : last_->reactions[n](k));
      }
      out += '\n';
    }
    writeFileAtomically(stage / "nodes.csv", out);

    out = "element,line,node1,node2,arc_length_mid_m";
    for (std::size_t c = 0; c < last_->elements.names.size(); ++c) {
      out += ',' + csvColumnName(last_->elements.names[c], last_->elements.units[c]);
    }
    out += '\n';
    for (int e = 0; e < model.elementCount(); ++e) {
      const BeamElement& element = model.elements[e];
      appendNumber(out, e);
      out += ',';
      appendNumber(out, elementLine[e]);
      out += ',';
      appendNumber(out, element.node[0]);
      out += ',';
      appendNumber(out, element.node[1]);
      out += ',';
      appendNumber(out, arc[element.node[0]] + 0.5 * restLength(model, e));
      for (const std::vector<double>& column : last_->elements.values) {
        out += ',';
        appendNumber(out, column[e]);
      }
      out += '\n';
    }
    writeFileAtomically(stage / "elements.csv", out);
  }

  if (spec_.vtk) {
    std::string out;
    out += "<?xml version=\"1.0\"?>\n";
    out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
    out += "  <Collection>\n";
    for (const auto& [loadFactor, file] : frames_) {
      out += "    <DataSet timestep=\"";
      appendNumber(out, loadFactor);
      out += "\" group=\"\" part=\"0\" file=\"" + xmlEscape(file) + "\"/>\n";
    }
    out += "  </Collection>\n";
    out += "</VTKFile>\n";
    writeFileAtomically(stage / (stageName_ + ".pvd"), out);
  }
}

void writeSummary(const std::string& outputDirectory, const std::vector<SummaryLine>& lines) {
  std::string text = "label,value,unit\n";
  for (const SummaryLine& line : lines) {
    text += line.label + ",";
    appendNumber(text, line.value);
    text += "," + line.unit + "\n";
  }
  writeFileAtomically(fs::path(outputDirectory) / "summary.csv", text);
}

}  // namespace pipelay
