// StageRunner's checkpoints: the run's whole state as named arrays (restart/checkpoint_file.h
// stores them), and a run resumed from them. Names, and why each is there:
//   state/{position,rotation,velocity,acceleration}   the configuration (rotation: w x y z)
//   stage_start/...                                    the same at the start of the stage
//   dynamic/{t0,t,dt,previous_force}, integers dynamic/{steps,iterations,cut_backs,attempt}
//                                                      where a dynamic stage is (inside one only)
//   loads/{node,follower,value}                        nodal loads acting since the last stage
//   module/<name>/<key>                                each module's history (PhysicsModule)
//   sea/{components,ramp}                              the sea ([a w k mu eps] each): a recovery
//                                                      checks the scene makes it bit for bit
//   summary/values, strings summary/{labels,units}     the finished stages' summary lines
//   envelope/{min,max}, strings envelope/{labels,units} extremes over every step so far
//   model/{rest_length,active}                         what winches and releases changed
//   dynamic/winch_length                               the stage's winch (inside a stage)
//   strings model, modules                             what the scene must match
#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "solver/parallel.h"
#include "stages/stage_runner.h"
#include "waves/wave_field.h"

namespace pipelay {

namespace {

std::vector<double> flatten(const Configuration& c, const std::string& what) {
  std::vector<double> out;
  for (int n = 0; n < c.nodeCount(); ++n) {
    if (what == "position") out.insert(out.end(), c.position[n].data(), c.position[n].data() + 3);
    if (what == "rotation") {
      const Eigen::Quaterniond& q = c.rotation[n];
      out.insert(out.end(), {q.w(), q.x(), q.y(), q.z()});
    }
    if (what == "velocity") out.insert(out.end(), c.velocity[n].data(), c.velocity[n].data() + 6);
    if (what == "acceleration")
      out.insert(out.end(), c.acceleration[n].data(), c.acceleration[n].data() + 6);
  }
  return out;
}

const std::vector<double>& anyArray(const Checkpoint& c, const std::string& name) {
  auto it = c.arrays.find(name);
  if (it == c.arrays.end()) throw CheckpointError("checkpoint: no array '" + name + "'");
  return it->second;
}

const std::vector<double>& array(const Checkpoint& c, const std::string& name, size_t size) {
  const std::vector<double>& a = anyArray(c, name);
  if (a.size() != size)
    throw CheckpointError("checkpoint: array '" + name + "' has " + std::to_string(a.size()) +
                          " values, this model needs " + std::to_string(size));
  return a;
}

void saveConfiguration(const Configuration& c, const std::string& prefix, Checkpoint& out) {
  for (const char* what : {"position", "rotation", "velocity", "acceleration"})
    out.arrays[prefix + "/" + what] = flatten(c, what);
}

Configuration loadConfiguration(const Checkpoint& cp, const std::string& prefix, int nodes,
                                double time) {
  Configuration c;
  const std::vector<double>& x = array(cp, prefix + "/position", 3 * nodes);
  const std::vector<double>& q = array(cp, prefix + "/rotation", 4 * nodes);
  const std::vector<double>& v = array(cp, prefix + "/velocity", 6 * nodes);
  const std::vector<double>& a = array(cp, prefix + "/acceleration", 6 * nodes);
  for (int n = 0; n < nodes; ++n) {
    c.position.emplace_back(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
    c.rotation.emplace_back(q[4 * n], q[4 * n + 1], q[4 * n + 2], q[4 * n + 3]);
    c.velocity.push_back(Eigen::Map<const Vector6d>(v.data() + 6 * n));
    c.acceleration.push_back(Eigen::Map<const Vector6d>(a.data() + 6 * n));
  }
  c.time = time;
  return c;
}

// What the model is, as text: a checkpoint only fits a model with the same lines and elements.
std::string describeModel(const Model& model) {
  std::ostringstream s;
  s << model.nodeCount() << " nodes, " << model.elementCount() << " elements; lines";
  for (const Line& line : model.lines)
    s << " " << line.name << " (nodes " << line.firstNode << "-" << line.lastNode << ")";
  return s.str();
}

// A list of strings as one: each item ends with a newline (so empty items survive).
std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) out += p + "\n";
  return out;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string listed(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

long long integer(const Checkpoint& c, const std::string& name) {
  auto it = c.integers.find(name);
  if (it == c.integers.end()) throw CheckpointError("checkpoint: no integer '" + name + "'");
  return it->second;
}

std::string text(const Checkpoint& c, const std::string& name) {
  auto it = c.strings.find(name);
  if (it == c.strings.end()) throw CheckpointError("checkpoint: no string '" + name + "'");
  return it->second;
}

}  // namespace

Checkpoint StageRunner::makeCheckpoint(int stage, const DynamicProgress* progress) const {
  Checkpoint cp;
  cp.sceneHash = scene_.hash;
  cp.stageIndex = stage;
  cp.stageName = scene_.stages[stage].name;
  cp.stageFinished = progress == nullptr;
  cp.time = configuration_.time;
  saveConfiguration(configuration_, "state", cp);
  if (progress) {
    saveConfiguration(progress->stageStart, "stage_start", cp);
    cp.arrays["dynamic/t0"] = {progress->t0};
    cp.arrays["dynamic/t"] = {progress->t};
    cp.arrays["dynamic/dt"] = {progress->dt};
    cp.arrays["dynamic/previous_force"] = progress->previousForce;
    cp.integers["dynamic/steps"] = progress->steps;
    cp.integers["dynamic/iterations"] = progress->iterations;
    cp.integers["dynamic/cut_backs"] = progress->cutBacks;
    cp.integers["dynamic/attempt"] = progress->attempt;
    cp.arrays["dynamic/winch_length"] = {progress->winchLength};
  }
  std::vector<double> restLength, active;
  for (const BeamElement& e : model_.elements) {
    restLength.push_back(e.restLength);
    active.push_back(e.active ? 1 : 0);
  }
  cp.arrays["model/rest_length"] = restLength;
  cp.arrays["model/active"] = active;
  std::vector<std::string> envelopeLabels, envelopeUnits;
  std::vector<double> lows, highs;
  for (const auto& [label, e] : envelope_) {
    envelopeLabels.push_back(label);
    envelopeUnits.push_back(e.unit);
    lows.push_back(e.min);
    highs.push_back(e.max);
  }
  cp.strings["envelope/labels"] = joined(envelopeLabels);
  cp.strings["envelope/units"] = joined(envelopeUnits);
  cp.arrays["envelope/min"] = lows;
  cp.arrays["envelope/max"] = highs;
  std::vector<double> node, follower, value;
  for (const auto& [key, v] : loads_) {
    node.push_back(key.first);
    follower.push_back(key.second ? 1 : 0);
    value.insert(value.end(), v.data(), v.data() + 6);
  }
  cp.arrays["loads/node"] = node;
  cp.arrays["loads/follower"] = follower;
  cp.arrays["loads/value"] = value;
  std::vector<std::string> names, labels, units;
  for (const auto& module : modules_) {
    names.push_back(module->name());
    ModuleState state;
    module->saveState(state);
    for (auto& [key, values] : state) cp.arrays["module/" + module->name() + "/" + key] = values;
  }
  std::vector<double> values;
  for (const SummaryLine& line : stageLines_) {
    labels.push_back(line.label);
    units.push_back(line.unit);
    values.push_back(line.value);
  }
  cp.arrays["summary/values"] = values;
  cp.strings["summary/labels"] = joined(labels);
  cp.strings["summary/units"] = joined(units);
  if (sea_) {
    cp.arrays["sea/components"] = packComponents(sea_->components());
    cp.arrays["sea/ramp"] = {sea_->ramp()};
  }
  cp.strings["model"] = describeModel(model_);
  cp.strings["modules"] = joined(names);
  cp.integers["ranks"] = mpiSize();  // for the record: any number of ranks may restart it
  return cp;
}

void StageRunner::writeCheckpointFile(const std::string& directory, const std::string& name,
                                      int stage, const DynamicProgress* progress) {
  ScopedTimer timer(timers_, "checkpoint");
  settleCheckpoints();
  auto cp = std::make_shared<const Checkpoint>(makeCheckpoint(stage, progress));  // collective
  if (mpiRank() != 0) return;
  ++checkpointsWritten_;
  checkpointWriter_.submit([cp, directory, name] {
    std::filesystem::create_directories(directory);
    writeCheckpoint(directory + "/" + name, *cp);
  });
}

void StageRunner::settleCheckpoints() {
  std::string problem;
  if (mpiRank() == 0) {
    try {
      checkpointWriter_.wait();
    } catch (const std::exception& e) {
      problem = e.what();
    }
  }
  // Every rank learns whether the root could write it: a run that cannot checkpoint stops.
  if (globalMax(problem.empty() ? 0.0 : 1.0) > 0)
    throw StageFailure(problem.empty() ? "the root rank could not write a checkpoint" : problem);
}

void StageRunner::checkSameSea(const Checkpoint& cp) const {
  const std::vector<double> mine = sea_ ? packComponents(sea_->components()) : std::vector<double>();
  const auto components = cp.arrays.find("sea/components");
  const std::vector<double> saved = components == cp.arrays.end() ? std::vector<double>() : components->second;
  if (saved.size() != mine.size())
    throw CheckpointError("checkpoint: its sea has " + std::to_string(saved.size() / kWaveComponentFields) +
                          " wave components, the scene's " + std::to_string(mine.size() / kWaveComponentFields));
  for (size_t i = 0; i < mine.size(); ++i)
    if (std::memcmp(&mine[i], &saved[i], sizeof(double)) != 0)
      throw CheckpointError("checkpoint: the scene's sea differs from the checkpoint's (component " +
                            std::to_string(i / kWaveComponentFields) + ")");
  if (sea_) {
    const double ramp = sea_->ramp();
    if (std::memcmp(&ramp, &array(cp, "sea/ramp", 1)[0], sizeof(double)) != 0)
      throw CheckpointError("checkpoint: the scene's sea ramp differs from the checkpoint's");
  }
}

int StageRunner::restore(const Checkpoint& cp, const std::string& fromStage) {
  const std::string model = describeModel(model_);
  if (text(cp, "model") != model)
    throw CheckpointError("checkpoint: written for a model of " + text(cp, "model") +
                          "; this scene's has " + model);
  int next = 0;
  if (fromStage.empty()) {
    if (cp.sceneHash != scene_.hash)
      throw CheckpointError("checkpoint: written for another scene (scene hash " + cp.sceneHash +
                            ", this scene's " + scene_.hash +
                            "); to go on with an edited scene, start one of its stages from a "
                            "stage's end with --from-stage NAME");
    checkSameSea(cp);
    next = cp.stageFinished ? cp.stageIndex + 1 : cp.stageIndex;
    if (next >= static_cast<int>(scene_.stages.size()))
      throw CheckpointError("checkpoint: written at the end of the scene's last stage ('" +
                            cp.stageName + "'): nothing is left to run");
  } else {
    if (!cp.stageFinished)
      throw CheckpointError("checkpoint: --from-stage needs a checkpoint written at the end of a "
                            "stage; this one is inside stage '" + cp.stageName + "' at t = " +
                            std::to_string(cp.time) + " s");
    next = -1;
    for (size_t i = 0; i < scene_.stages.size(); ++i)
      if (scene_.stages[i].name == fromStage) next = static_cast<int>(i);
    if (next < 0) throw CheckpointError("checkpoint: the scene has no stage named '" + fromStage + "'");
  }

  const int nodes = model_.nodeCount();
  configuration_ = loadConfiguration(cp, "state", nodes, cp.time);
  const std::vector<double>& node = anyArray(cp, "loads/node");
  const std::vector<double>& follower = array(cp, "loads/follower", node.size());
  const std::vector<double>& value = array(cp, "loads/value", 6 * node.size());
  loads_.clear();
  for (size_t i = 0; i < node.size(); ++i) {
    if (!(node[i] >= 0 && node[i] < nodes))
      throw CheckpointError("checkpoint: a nodal load acts on node " + std::to_string(node[i]));
    loads_[{static_cast<int>(node[i]), follower[i] != 0}] = Eigen::Map<const Vector6d>(value.data() + 6 * i);
  }
  // Module histories: in a recovery the modules must be the checkpoint's; a stage of an edited
  // scene may add modules (they start without history) or drop some.
  const std::vector<std::string> saved = split(text(cp, "modules"));
  std::vector<std::string> mine;
  for (const auto& module : modules_) mine.push_back(module->name());
  if (fromStage.empty() && saved != mine)
    throw CheckpointError("checkpoint: its modules (" + listed(saved) + ") are not this scene's (" +
                          listed(mine) + ")");
  for (const auto& module : modules_) {
    const std::string prefix = "module/" + module->name() + "/";
    ModuleState state;
    for (const auto& [name, values] : cp.arrays)
      if (name.compare(0, prefix.size(), prefix) == 0) state[name.substr(prefix.size())] = values;
    if (std::find(saved.begin(), saved.end(), module->name()) == saved.end()) continue;
    try {
      module->restoreState(state);
    } catch (const std::runtime_error& e) {
      throw CheckpointError(std::string("checkpoint: ") + e.what());
    }
  }
  const std::vector<double>& restLength = array(cp, "model/rest_length", model_.elements.size());
  const std::vector<double>& active = array(cp, "model/active", model_.elements.size());
  for (size_t e = 0; e < model_.elements.size(); ++e) {
    model_.elements[e].restLength = restLength[e];
    model_.elements[e].active = active[e] != 0;
  }
  findOrphans(false);
  envelope_.clear();
  envelopeKeys_.clear();
  envelopeSlots_.clear();
  const std::vector<std::string> envelopeLabels = split(text(cp, "envelope/labels"));
  const std::vector<std::string> envelopeUnits = split(text(cp, "envelope/units"));
  const std::vector<double>& lows = array(cp, "envelope/min", envelopeLabels.size());
  const std::vector<double>& highs = array(cp, "envelope/max", envelopeLabels.size());
  if (envelopeUnits.size() != envelopeLabels.size())
    throw CheckpointError("checkpoint: envelope units do not match");
  for (size_t i = 0; i < envelopeLabels.size(); ++i)
    envelope_[envelopeLabels[i]] = {lows[i], highs[i], envelopeUnits[i]};
  stageLines_.clear();
  const std::vector<std::string> labels = split(text(cp, "summary/labels"));
  const std::vector<std::string> units = split(text(cp, "summary/units"));
  const std::vector<double>& values = array(cp, "summary/values", labels.size());
  if (units.size() != labels.size()) throw CheckpointError("checkpoint: summary units do not match");
  for (size_t i = 0; i < labels.size(); ++i) stageLines_.push_back({labels[i], values[i], units[i]});

  resume_.reset();
  if (!cp.stageFinished) {
    DynamicProgress p;
    p.stageStart = loadConfiguration(cp, "stage_start", nodes, 0.0);
    p.t0 = array(cp, "dynamic/t0", 1)[0];
    p.t = array(cp, "dynamic/t", 1)[0];
    p.dt = array(cp, "dynamic/dt", 1)[0];
    p.stageStart.time = p.t0;
    p.previousForce = array(cp, "dynamic/previous_force", 6 * static_cast<size_t>(nodes));
    p.steps = static_cast<int>(integer(cp, "dynamic/steps"));
    p.iterations = static_cast<int>(integer(cp, "dynamic/iterations"));
    p.cutBacks = static_cast<int>(integer(cp, "dynamic/cut_backs"));
    p.attempt = static_cast<int>(integer(cp, "dynamic/attempt"));
    p.winchLength = array(cp, "dynamic/winch_length", 1)[0];
    resume_ = std::move(p);
  }
  return next;
}

}  // namespace pipelay
