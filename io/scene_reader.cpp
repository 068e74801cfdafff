// Reads a scene file into a Scene, checking everything the format allows before anything is built:
// every problem is collected as "file:line:col: key.path: message" (1-based line and column), the
// list is sorted by position and thrown as one SceneError.
//
// yaml-cpp notes that shape this file:
//  - operator[] on a non-const Node inserts keys, and Node::operator= rebinds the node it referred
//    to inside the tree; so nodes are only read through iteration and copy-construction, never
//    assigned (Node::reset where a rebinding is needed).
//  - Mark() of an undefined node throws, and the mark of an empty value ("key:" with nothing after
//    it) points past the key's line; such values are reported at their key.
//  - A quoted scalar has tag "!", a plain one "?": "5" (quoted) is a string, not a number.
#include "scene_reader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "catalogue.h"
#include "restart/checkpoint_file.h"
#include "scene_reader_detail.h"
#include "solver/nox_solver.h"

namespace pipelay {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sanity caps, so that a typo ("elements: 1e9") is an error rather than an exhausted memory.
constexpr long long kMaxElementsPerLine = 10000000;
constexpr long long kMaxLoadSteps = 1000000;

std::string joinStrings(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string formatNumber(double value, int digits = 6) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

// ---------------------------------------------------------------------------------------------
// The format's keys, level by level: the reader's valid-key lists and sceneReference() both come
// from these tables, so the two cannot drift apart.

struct KeyDoc {
  std::string name;
  std::string type;  // type, unit, required/default, constraints
  std::string doc;
};

const std::vector<KeyDoc>& topKeys() {
  static const std::vector<KeyDoc> keys = {
      {"title", "string, optional", "Free text naming the scene."},
      {"environment", "map, optional",
       "The surroundings (below). Setting a key that no module in `modules:` reads is an error."},
      {"sections", "list of maps, required, non-empty", "Pipe cross-sections (below)."},
      {"lines", "list of maps, required, non-empty",
       "Straight pipe lines, each meshed into beam elements (below)."},
      {"modules", "map, required",
       "The physics modules to switch on: module name -> map of its parameters (`{}` or empty when "
       "it takes none). Only the modules named here act; see MODULES below."},
      {"solver", "map, optional", "Newton solver settings (below)."},
      {"output", "map, optional", "Which result files are written (below)."},
      {"stages", "list of maps, required, non-empty",
       "Analysis stages, run in order; each starts from the state the previous one ended in."},
  };
  return keys;
}

const std::vector<KeyDoc>& environmentKeys() {
  static const std::vector<KeyDoc> keys = {
      {"gravity", "number, m/s^2, > 0, default 9.81", "Acceleration of gravity, acting along -z."},
      {"water_density", "number, kg/m^3, > 0, default 1025", "Density of the sea water."},
      {"water_depth", "number, m, > 0, default: no water",
       "Still-water depth; the (flat) seabed is at z = surface_level - water_depth."},
      {"surface_level", "number, m, default 0", "z of the still-water surface (z is up)."},
  };
  return keys;
}

const std::vector<KeyDoc>& sectionKeys() {
  static const std::vector<KeyDoc> keys = {
      {"name", "string, required, unique", "The name lines use to refer to the section."},
      {"outer_diameter", "number, m, required, > 0", "Outer diameter of the pipe wall."},
      {"wall_thickness", "number, m, required, > 0 and < outer_diameter/2", "Wall thickness."},
      {"youngs_modulus", "number, Pa, required, > 0", "Young's modulus E of the wall material."},
      {"poisson_ratio", "number, -, required, in [0, 0.5)",
       "Poisson's ratio of the wall material."},
      {"density", "number, kg/m^3, required, >= 0", "Density of the wall material."},
      {"EA", "number, N, optional, > 0, default: derived from geometry and E",
       "Axial stiffness override."},
      {"EI", "number, N m^2, optional, > 0, default: derived from geometry and E",
       "Bending stiffness override."},
      {"GJ", "number, N m^2, optional, > 0, default: derived from geometry, E and poisson_ratio",
       "Torsional stiffness override."},
      {"mass_per_length",
       "number, kg/m, optional, >= 0, default: derived from geometry and density",
       "Mass per unit length override (0 means: derive it)."},
      {"contents_density", "number, kg/m^3, optional, >= 0, default 0 (empty)",
       "Density of what fills the bore (its weight joins gravity, its pressure buoyancy); the sea "
       "water density for a flooded pipe."},
      {"cable", "true/false, default false",
       "A wire rope or chain (an A&R cable): its small EI only steadies the solve, so the checks "
       "that reject sharply bent pipe elements do not apply to it."},
  };
  return keys;
}

const std::vector<KeyDoc>& lineKeys() {
  static const std::vector<KeyDoc> keys = {
      {"name", "string, required, unique, without '.'",
       "Also names the line's node sets <name>.start, <name>.end, <name>.all and <name>.node<k> "
       "(k from 0 at the start)."},
      {"section", "string, required", "The name of one of the `sections:`."},
      {"start", "[x, y, z], m, required", "Position of the first node."},
      {"end", "[x, y, z], m, required, != start", "Position of the last node."},
      {"elements", "integer >= 1 (at most 10^7)",
       "Number of equal elements. Give exactly one of `elements` and `element_lengths`."},
      {"element_lengths",
       "list of numbers, m, each > 0, summing to |end - start| (to 1e-9 relative)",
       "Element lengths from start to end."},
      {"segments", "list of maps (below), instead of section and elements",
       "Parts of the line with their own section, from start to end: a pipe and the A&R cable "
       "joined to it, say. Their lengths sum to |end - start|."},
  };
  return keys;
}

const std::vector<KeyDoc>& segmentKeys() {
  static const std::vector<KeyDoc> keys = {
      {"name", "string, required, unique in its line, without '.'",
       "Names the node sets <line>.<name>.start, .end and .all, and the segment a winch pays out."},
      {"section", "string, required", "The name of one of the `sections:`."},
      {"length", "number, m, > 0, required", "Unstretched length."},
      {"elements", "integer >= 1, required", "Number of equal elements."},
  };
  return keys;
}

const std::vector<KeyDoc>& solverKeys() {
  static const std::vector<KeyDoc> keys = {
      {"linear_solver",
       "string, default \"default\", one of: " + joinStrings(linearSolverNames(), ", "),
       "Linear solver for the Newton steps; \"default\" picks the fastest correct one for the "
       "number "
       "of MPI ranks."},
      {"max_iterations", "integer >= 1, default 30", "Newton iterations allowed per load step."},
      {"newton", "string, default \"full\", one of: full, modified",
       "\"full\": a new tangent in every iteration (quadratic convergence). \"modified\": after "
       "a step's first iteration the residual is evaluated alone and the last tangent is reused "
       "while its steps contract to a tenth; a step also converges when the reused tangent's next "
       "update, over 1 - its contraction, meets relative_update_tolerance (an estimate of the "
       "iterate's error). Fewer tangents, each iteration cheaper. Applies to every stage."},
      {"relative_update_tolerance", "number, -, > 0, default 1e-8",
       "Convergence tolerance on the relative update |delta d| / |d|."},
      {"residual_tolerance", "number, N and N m, > 0, default 1e-6",
       "Convergence tolerance on the residual norm |R|_2."},
      {"line_search_fallback", "true/false, default true",
       "Retry a failed full-Newton solve with a backtracking line search."},
  };
  return keys;
}

const std::vector<KeyDoc>& outputKeys() {
  static const std::vector<KeyDoc> keys = {
      {"csv", "true/false, default true", "Write CSV tables of the results."},
      {"vtk", "true/false, default true", "Write VTK files of the results."},
  };
  return keys;
}

const std::vector<KeyDoc>& stageKeys() {
  static const std::vector<KeyDoc> keys = {
      {"name", "string, required, unique", "The stage's name in output."},
      {"type", "string, default \"static\", one of: static, dynamic",
       "The kind of analysis: load stepping to equilibrium, or HHT-alpha time integration."},
      {"duration", "number, s, > 0, required for a dynamic stage",
       "Simulated time of a dynamic stage; prescribed motions and loads ramp over it."},
      {"time_step", "number, s, > 0, required for a dynamic stage",
       "Time step of a dynamic stage (cut back automatically when Newton fails)."},
      {"alpha", "number, in [-1/3, 0], default -0.05",
       "HHT-alpha parameter of a dynamic stage (0: trapezoidal rule, no numerical damping)."},
      {"output_every", "integer >= 1, default 1",
       "A dynamic stage writes a VTK frame every this many steps."},
      {"mass", "string, default \"lumped\", one of: lumped, consistent",
       "The pipe's mass matrix in a dynamic stage: half of each element's mass at each node, or "
       "the consistent translational mass of linear interpolation, m L / 6 [2 1; 1 2] per "
       "direction (rotary inertia stays lumped)."},
      {"checkpoint_every", "integer >= 1, optional (dynamic stages)",
       "Write a checkpoint every this many time steps (besides the one at the end of every "
       "stage); the last two are kept."},
      {"checkpoint_interval", "number, s, > 0, optional (dynamic stages)",
       "Write a checkpoint every this much simulated time."},
      {"rayleigh_damping", "list of two numbers >= 0, [a0 (1/s), a1 (s)], default [0, 0]",
       "Rayleigh damping C = a0 M + a1 K of a dynamic stage (K: the beam's tangent stiffness); "
       "damping ratio a0 / (2 omega) + a1 omega / 2 at angular frequency omega."},
      {"history", "list of node sets, optional (dynamic stages)",
       "Nodes whose displacements history.csv records at every time step, besides the modules' "
       "figures (top tension, touchdown, ...)."},
      {"load_steps",
       "integer >= 1 (at most 10^6), or a list of increasing factors in (0, 1] ending at 1; "
       "default 1",
       "How the stage's loads and prescribed motions are ramped: N gives the factors 1/N, 2/N, "
       "..., "
       "1."},
      {"winch",
       "map, optional: {segment: <line>.<segment>, pay_out: m} or {segment, speed: m/s, ramp: s}",
       "A winch at the segment's end (the line's end side) pays it out (> 0) or in (< 0): its "
       "unstretched length changes by pay_out over the stage, or at speed through a dynamic "
       "stage (reached smoothly over `ramp` seconds, as a winch accelerates); all its elements "
       "stretch alike (no remeshing). Its tension and length are reported."},
      {"release", "list of segments, optional",
       "Segments taken out of the model from this stage on (an A&R cable let go): their "
       "elements no longer act and their other nodes stay where they are."},
      {"inactive_modules", "list of module names, optional",
       "Modules of the scene that sit this stage out (their history stays): hydrodynamics only in "
       "the dynamic stages, say (not waves or vessel: they belong to the whole scene)."},
      {"vessel_speed", "number, m/s, optional",
       "The vessel's steady forward speed from this stage on (the vessel module's `speed` until "
       "then); it moves on from where it is."},
      {"stop_when", "map, optional (dynamic stages): {node: SET, z_below: m} or {node, z_above}",
       "Ends the stage early, once any node of the set is below (above) the height; loads and "
       "prescribed motions stay where they had got to."},
      {"boundary_conditions", "list of maps, optional", "Supports and prescribed motions (below)."},
      {"loads", "list of maps, optional", "Nodal forces and moments (below)."},
  };
  return keys;
}

const std::vector<KeyDoc>& boundaryConditionKeys() {
  static const std::vector<KeyDoc> keys = {
      {"node", "string, required: <line>.start, <line>.end, <line>.all or <line>.node<k>",
       "The node set the condition applies to."},
      {"fix", "\"all\" or a list of dofs from x, y, z, rx, ry, rz",
       "DOFs held at their values at the start of the stage."},
      {"displacement", "[ux, uy, uz], m",
       "Target displacement x - X0, reached linearly over the stage. Conflicts with fixing x, y or "
       "z."},
      {"follow_vessel", "true/false, default false; needs the `vessel` module",
       "The nodes follow the vessel's hang-off point (translations; rotations stay free)."},
      {"rotation", "[rx, ry, rz], rad",
       "Target rotation vector from the reference triad, reached linearly over the stage. "
       "Conflicts "
       "with fixing rx, ry or rz."},
  };
  return keys;
}

const std::vector<KeyDoc>& loadKeys() {
  static const std::vector<KeyDoc> keys = {
      {"node", "string, required: <line>.start, <line>.end, <line>.all or <line>.node<k>",
       "The node set that carries the load."},
      {"force", "[Fx, Fy, Fz], N, default [0, 0, 0]", "Force, ramped over the stage."},
      {"moment", "[Mx, My, Mz], N m, default [0, 0, 0]", "Moment, ramped over the stage."},
      {"follower", "true/false, default false",
       "true: force and moment turn with the node's triad; false: fixed global directions."},
  };
  return keys;
}

std::vector<std::string> keyNames(const std::vector<KeyDoc>& keys) {
  std::vector<std::string> names;
  for (const KeyDoc& key : keys) names.push_back(key.name);
  return names;
}

const std::vector<std::string>& dofNames() {
  static const std::vector<std::string> names = {"x", "y", "z", "rx", "ry", "rz"};
  return names;
}

const char* kindName(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::Number:
      return "number";
    case ParameterKind::Vector3:
      return "[x, y, z]";
    case ParameterKind::Boolean:
      return "true/false";
    case ParameterKind::String:
      return "string";
    case ParameterKind::NumberList:
      return "list of numbers";
    case ParameterKind::StringList:
      return "list of strings";
    case ParameterKind::File:
      return "file path (relative to the scene's folder)";
  }
  return "value";
}

// "> 0", ">= 0 and <= 1", ... ; empty when unbounded.
std::string rangeText(double minimum, bool minimumExclusive, double maximum,
                      bool maximumExclusive) {
  std::string out;
  if (std::isfinite(minimum)) out = (minimumExclusive ? "> " : ">= ") + formatNumber(minimum);
  if (std::isfinite(maximum))
    out += (out.empty() ? "" : " and ") + std::string(maximumExclusive ? "< " : "<= ") +
           formatNumber(maximum);
  return out;
}

struct Range {
  double minimum = -kInf;
  bool minimumExclusive = false;
  double maximum = kInf;
  bool maximumExclusive = false;
  bool contains(double v) const {
    if (minimumExclusive ? !(v > minimum) : !(v >= minimum)) return false;
    if (maximumExclusive ? !(v < maximum) : !(v <= maximum)) return false;
    return true;
  }
  std::string text() const {
    if (std::isfinite(minimum) && std::isfinite(maximum))
      return "in " + std::string(minimumExclusive ? "(" : "[") + formatNumber(minimum) + ", " +
             formatNumber(maximum) + (maximumExclusive ? ")" : "]");
    return rangeText(minimum, minimumExclusive, maximum, maximumExclusive);
  }
};
const Range kAny{};
const Range kPositive{0.0, true};
const Range kNonNegative{0.0, false};

Range rangeOf(const ParameterSpec& spec) {
  return Range{spec.minimum, spec.minimumExclusive, spec.maximum, false};
}

// ---------------------------------------------------------------------------------------------

// A value in the document: the node (undefined when the key is absent), where to report it, and
// its key path.
struct Field {
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
  bool present = false;
};

std::string childPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// How a value looks, for "but is ..." messages.
std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "empty";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  if (node.Tag() == "!") return "the string \"" + node.Scalar() + "\"";
  return "'" + node.Scalar() + "'";
}

class Reader {
 public:
  Reader(std::string path, const std::vector<ModuleInfo>& catalogue)
      : path_(std::move(path)), catalogue_(catalogue) {}

  Scene read(const YAML::Node& root);

  std::vector<std::string> problems() {
    std::stable_sort(problems_.begin(), problems_.end(), [](const Problem& a, const Problem& b) {
      return a.line != b.line ? a.line < b.line : a.column < b.column;
    });
    std::vector<std::string> out;
    for (const Problem& p : problems_) out.push_back(p.text);
    return out;
  }

  void report(const YAML::Mark& mark, const std::string& keyPath, const std::string& message) {
    const int line = mark.is_null() ? 1 : mark.line + 1;
    const int column = mark.is_null() ? 1 : mark.column + 1;
    problems_.push_back({line, column,
                         path_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                             (keyPath.empty() ? "" : keyPath + ": ") + message});
  }
  void report(const Field& f, const std::string& message) { report(f.mark, f.path, message); }

 private:
  struct Problem {
    int line, column;
    std::string text;
  };

  std::string where(const YAML::Mark& mark) const {
    if (mark.is_null()) return path_ + ":1:1";
    return path_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }
  static std::string lineColumn(const YAML::Mark& mark) {
    return std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }

  // --- navigation
  static Field field(const Field& map, const std::string& key) {
    Field f;
    f.path = childPath(map.path, key);
    f.mark = map.mark;
    if (!map.node.IsDefined() || !map.node.IsMap()) return f;
    for (auto it = map.node.begin(); it != map.node.end(); ++it) {
      if (!it->first.IsScalar() || it->first.Scalar() != key) continue;
      f.node.reset(it->second);
      f.present = true;
      f.mark = it->second.IsNull() ? it->first.Mark() : it->second.Mark();
      break;
    }
    return f;
  }
  Field required(const Field& map, const std::string& key) {
    Field f = field(map, key);
    if (!f.present) report(map.mark, f.path, "required key is missing");
    return f;
  }
  static std::vector<Field> items(const Field& list) {
    std::vector<Field> out;
    if (!list.node.IsDefined() || !list.node.IsSequence()) return out;
    for (auto it = list.node.begin(); it != list.node.end(); ++it) {
      Field f;
      f.node.reset(*it);
      f.mark = it->IsNull() ? list.mark : it->Mark();
      f.path = list.path + "[" + std::to_string(out.size()) + "]";
      f.present = true;
      out.push_back(f);
    }
    return out;
  }

  // --- unknown keys
  std::vector<std::string> elsewhereHints(const std::string& key, const std::string& level) const;
  std::string unknownKeyMessage(const std::string& key, const std::vector<std::string>& valid,
                                const std::string& level, const std::string& noKeysNote) const;
  // Reports unknown, duplicate and non-scalar keys of a map.
  void checkKeys(const Field& map, const std::vector<std::string>& valid,
                 const std::string& noKeysNote = "");
  // A map (or, when allowNull, an empty value); reports and returns false otherwise.
  bool expectMap(const Field& f, const std::string& what, bool allowNull) {
    if (f.node.IsMap() || (allowNull && f.node.IsNull())) return true;
    report(f, "must be " + what + " but is " + describe(f.node));
    return false;
  }
  bool expectList(const Field& f, const std::string& what, bool allowNull) {
    if (f.node.IsSequence() || (allowNull && f.node.IsNull())) return true;
    report(f, "must be " + what + " but is " + describe(f.node));
    return false;
  }

  // --- values
  std::optional<double> number(const Field& f, const std::string& noun = "a number");
  std::optional<double> number(const Field& f, const Range& range);
  std::optional<long long> integer(const Field& f, long long minimum, long long maximum = INT_MAX);
  std::optional<bool> boolean(const Field& f);
  std::optional<std::string> string(const Field& f);
  std::optional<Eigen::Vector3d> vector3(const Field& f, const Range& range = kAny);
  std::optional<std::vector<double>> numberList(const Field& f, const Range& range);
  std::optional<std::vector<std::string>> stringList(const Field& f);
  bool checkChoice(const Field& f, const std::string& value,
                   const std::vector<std::string>& choices);
  static std::string valueText(const Field& f, double value) {
    return f.node.IsScalar() ? f.node.Scalar() : formatNumber(value);
  }
  // The value of an optional (or, when req, required) key, checked against a range.
  std::optional<double> numberKey(const Field& map, const std::string& key, bool req,
                                  const Range& range) {
    Field f = req ? required(map, key) : field(map, key);
    if (!f.present) return std::nullopt;
    return number(f, range);
  }
  std::optional<std::string> uniqueName(const Field& map, std::map<std::string, YAML::Mark>& seen,
                                        const std::string& kind);

  // --- the scene's parts
  void readEnvironment(const Field& top, Scene& scene);
  void readSections(const Field& top, Scene& scene);
  void readLines(const Field& top, Scene& scene);
  // A section name that must be one of `sections:` (reported otherwise; returned either way).
  std::optional<std::string> sectionName(const Field& section);
  void readSegments(const Field& list, double lineLength, LineSpec& spec);
  // winch, release, stop_when of a stage.
  void readInstallationKeys(const Field& stageField, StageSpec& stage);
  std::optional<std::string> segmentName(const Field& f);
  void readModules(const Field& top, Scene& scene);
  ModuleParameters readModuleBlock(const ModuleInfo& info, const Field& block);
  void readSolver(const Field& top, Scene& scene);
  void readOutput(const Field& top, Scene& scene);
  void readStages(const Field& top, Scene& scene);
  std::optional<std::vector<double>> readLoadSteps(const Field& f);
  NodeRef readNodeRef(const Field& map);
  // A node set named by a scalar field, checked against the scene's lines.
  NodeRef nodeSet(const Field& node);
  void readBoundaryCondition(const Field& f, StageSpec& stage);
  void readLoad(const Field& f, StageSpec& stage);
  void checkEnvironmentUse();

  std::string path_;
  const std::vector<ModuleInfo>& catalogue_;
  std::vector<Problem> problems_;

  std::set<std::string> sectionNames_;
  std::vector<std::string> lineNames_;
  std::vector<std::string> nodeSets_;
  std::map<std::string, long long> lineNodeCount_;  // nodes of each line, for <line>.node<k>
  std::vector<std::string> segmentNames_;           // "<line>.<segment>"
  const Scene* scene_ = nullptr;  // the scene being read (modules are read before the stages)
  bool moduleNamed(const std::string& name) const {
    if (!scene_) return false;
    for (const auto& m : scene_->modules)
      if (m.first == name) return true;
    return false;
  }
  std::vector<std::pair<std::string, YAML::Mark>> environmentSet_;  // keys the scene set
  bool modulesKnown_ = false;  // `modules:` was readable, so environment use can be judged
  std::vector<const ModuleInfo*> sceneModules_;
};

// --- unknown keys -------------------------------------------------------------------------------

// Where else in the format `key` would be valid (a key in the wrong place).
std::vector<std::string> Reader::elsewhereHints(const std::string& key,
                                                const std::string& level) const {
  std::vector<std::string> hints;
  if (level != "" && contains(keyNames(topKeys()), key))
    hints.push_back("a top-level key (check the indentation)");
  if (level != "environment" && contains(keyNames(environmentKeys()), key))
    hints.push_back("an environment key (put it under `environment:`)");
  if (level != "modules")
    for (const ModuleInfo& info : catalogue_)
      if (info.name == key) hints.push_back("a module (list it under `modules:`)");
  for (const ModuleInfo& info : catalogue_) {
    if (level == "modules." + info.name) continue;
    for (const ParameterSpec& spec : info.parameters)
      if (spec.name == key)
        hints.push_back("a parameter of module '" + info.name +
                        "' (put it under `modules: " + info.name + ":`)");
  }
  return hints;
}

std::string Reader::unknownKeyMessage(const std::string& key, const std::vector<std::string>& valid,
                                      const std::string& level,
                                      const std::string& noKeysNote) const {
  std::string message = "unknown key";
  const std::string guess = detail::closestMatch(key, valid);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  const std::vector<std::string> hints = elsewhereHints(key, level);
  if (!hints.empty()) message += "; '" + key + "' is " + joinStrings(hints, " and ");
  if (guess.empty() && hints.empty()) {
    if (valid.empty())
      message += noKeysNote.empty() ? " (no keys are valid here)" : " (" + noKeysNote + ")";
    else
      message += " (valid keys: " + joinStrings(valid, ", ") + ")";
  }
  return message;
}

void Reader::checkKeys(const Field& map, const std::vector<std::string>& valid,
                       const std::string& noKeysNote) {
  if (!map.node.IsDefined() || !map.node.IsMap()) return;
  std::map<std::string, YAML::Mark> seen;
  // The level's name as elsewhereHints knows it: "" (top), "environment", "modules.<name>", ...
  std::string level = map.path;
  for (auto it = map.node.begin(); it != map.node.end(); ++it) {
    const YAML::Node key = it->first;  // a copy: it-> points into a temporary
    if (!key.IsScalar()) {
      report(key.Mark(), map.path, "keys must be plain names, but one is " + describe(key));
      continue;
    }
    const std::string name = key.Scalar();
    const std::string path = childPath(map.path, name);
    auto previous = seen.find(name);
    if (previous != seen.end()) {
      report(key.Mark(), path,
             "duplicate key (first given at " + lineColumn(previous->second) +
                 "; this one is ignored)");
      continue;
    }
    seen.emplace(name, key.Mark());
    if (!contains(valid, name))
      report(key.Mark(), path, unknownKeyMessage(name, valid, level, noKeysNote));
  }
}

// --- values
// ---------------------------------------------------------------------------------------

std::optional<double> Reader::number(const Field& f, const std::string& noun) {
  if (!f.node.IsScalar() || f.node.Tag() == "!") {
    double ignored = 0;
    const bool quotedNumber = f.node.IsScalar() && YAML::convert<double>::decode(f.node, ignored);
    report(f, "must be " + noun + " but is " + describe(f.node) +
                  (quotedNumber ? " (remove the quotes)" : ""));
    return std::nullopt;
  }
  double value = 0;
  const std::string& text = f.node.Scalar();
  if (!YAML::convert<double>::decode(f.node, value)) {
    // Out of range ("1e400") parses with strtod as +-HUGE_VAL: not finite either.
    char* end = nullptr;
    errno = 0;
    std::strtod(text.c_str(), &end);
    if (!text.empty() && end && *end == '\0' && errno == ERANGE)
      report(f, "must be a finite number but is " + text + " (out of range)");
    else
      report(f, "must be " + noun + " but is '" + text + "'");
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    report(f, "must be a finite number but is " + text);
    return std::nullopt;
  }
  return value;
}

std::optional<double> Reader::number(const Field& f, const Range& range) {
  std::optional<double> value = number(f);
  if (value && !range.contains(*value)) {
    report(f, "must be " + range.text() + " but is " + valueText(f, *value));
    return std::nullopt;
  }
  return value;
}

std::optional<long long> Reader::integer(const Field& f, long long minimum, long long maximum) {
  std::optional<double> value = number(f, "an integer");
  if (!value) return std::nullopt;
  if (std::floor(*value) != *value || std::fabs(*value) > static_cast<double>(INT_MAX)) {
    report(f, "must be an integer but is " + valueText(f, *value));
    return std::nullopt;
  }
  if (*value < static_cast<double>(minimum)) {
    report(f,
           "must be an integer >= " + std::to_string(minimum) + " but is " + valueText(f, *value));
    return std::nullopt;
  }
  if (*value > static_cast<double>(maximum)) {
    report(f,
           "must be an integer <= " + std::to_string(maximum) + " but is " + valueText(f, *value));
    return std::nullopt;
  }
  return static_cast<long long>(*value);
}

std::optional<bool> Reader::boolean(const Field& f) {
  bool value = false;
  if (!f.node.IsScalar() || f.node.Tag() == "!" || !YAML::convert<bool>::decode(f.node, value)) {
    report(f, "must be true or false but is " + describe(f.node));
    return std::nullopt;
  }
  return value;
}

std::optional<std::string> Reader::string(const Field& f) {
  if (!f.node.IsScalar()) {
    report(f, "must be a string but is " + describe(f.node));
    return std::nullopt;
  }
  return f.node.Scalar();
}

std::optional<Eigen::Vector3d> Reader::vector3(const Field& f, const Range& range) {
  if (!f.node.IsSequence() || f.node.size() != 3) {
    report(f, "must be a list of 3 numbers [x, y, z] but is " + describe(f.node));
    return std::nullopt;
  }
  Eigen::Vector3d out;
  bool ok = true;
  int i = 0;
  for (const Field& entry : items(f)) {
    std::optional<double> v = number(entry, range);
    if (v)
      out[i] = *v;
    else
      ok = false;
    ++i;
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::vector<double>> Reader::numberList(const Field& f, const Range& range) {
  if (!f.node.IsSequence()) {
    report(f, "must be a list of numbers but is " + describe(f.node));
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (const Field& entry : items(f)) {
    std::optional<double> v = number(entry, range);
    if (v)
      out.push_back(*v);
    else
      ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::vector<std::string>> Reader::stringList(const Field& f) {
  if (!f.node.IsSequence()) {
    report(f, "must be a list of strings but is " + describe(f.node));
    return std::nullopt;
  }
  std::vector<std::string> out;
  bool ok = true;
  for (const Field& entry : items(f)) {
    std::optional<std::string> v = string(entry);
    if (v)
      out.push_back(*v);
    else
      ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

bool Reader::checkChoice(const Field& f, const std::string& value,
                         const std::vector<std::string>& choices) {
  if (choices.empty() || contains(choices, value)) return true;
  std::string message = "must be one of: " + joinStrings(choices, ", ") + " but is '" + value + "'";
  const std::string guess = detail::closestMatch(value, choices);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  report(f, message);
  return false;
}

std::optional<std::string> Reader::uniqueName(const Field& map,
                                              std::map<std::string, YAML::Mark>& seen,
                                              const std::string& kind) {
  Field f = required(map, "name");
  if (!f.present) return std::nullopt;
  std::optional<std::string> name = string(f);
  if (!name) return std::nullopt;
  if (name->empty()) {
    report(f, "must not be empty");
    return std::nullopt;
  }
  auto previous = seen.find(*name);
  if (previous != seen.end()) {
    report(f, "duplicate " + kind + " name '" + *name + "' (first used at " +
                  lineColumn(previous->second) + ")");
    return name;
  }
  seen.emplace(*name, f.mark);
  return name;
}

// --- the scene ----------------------------------------------------------------------------------

Scene Reader::read(const YAML::Node& root) {
  Scene scene;
  scene.path = path_;
  if (!root.IsDefined() || root.IsNull()) {
    report(YAML::Mark::null_mark(), "",
           "the scene is empty: expected a map with sections, lines, modules and stages");
    return scene;
  }
  Field top;
  top.node.reset(root);
  top.mark = root.Mark();
  top.present = true;
  if (!root.IsMap()) {
    report(top, "the scene must be a map of keys (title, sections, lines, ...) but is " +
                    describe(root));
    return scene;
  }
  checkKeys(top, keyNames(topKeys()));

  Field title = field(top, "title");
  if (title.present)
    if (std::optional<std::string> s = string(title)) scene.title = *s;

  scene_ = &scene;
  readEnvironment(top, scene);
  readSections(top, scene);
  readLines(top, scene);
  readModules(top, scene);
  readSolver(top, scene);
  readOutput(top, scene);
  readStages(top, scene);
  checkEnvironmentUse();
  return scene;
}

void Reader::readEnvironment(const Field& top, Scene& scene) {
  Field env = field(top, "environment");
  if (!env.present || !expectMap(env, "a map of environment keys", true)) return;
  checkKeys(env, keyNames(environmentKeys()));
  struct Entry {
    const char* key;
    double* target;
    Range range;
  };
  const Entry entries[] = {{"gravity", &scene.environment.gravity, kPositive},
                           {"water_density", &scene.environment.waterDensity, kPositive},
                           {"water_depth", &scene.environment.waterDepth, kPositive},
                           {"surface_level", &scene.environment.surfaceLevel, kAny}};
  for (const Entry& entry : entries) {
    Field f = field(env, entry.key);
    if (!f.present) continue;
    environmentSet_.emplace_back(entry.key, f.mark);
    if (std::optional<double> v = number(f, entry.range)) *entry.target = *v;
  }
}

void Reader::readSections(const Field& top, Scene& scene) {
  Field list = required(top, "sections");
  if (!list.present || !expectList(list, "a list of sections", false)) return;
  if (list.node.size() == 0) report(list, "must list at least one section");
  std::map<std::string, YAML::Mark> names;
  for (const Field& s : items(list)) {
    if (!expectMap(s, "a map of section keys", false)) continue;
    checkKeys(s, keyNames(sectionKeys()));
    SectionSpec spec;
    if (std::optional<std::string> name = uniqueName(s, names, "section")) {
      spec.name = *name;
      sectionNames_.insert(*name);
    }
    std::optional<double> od = numberKey(s, "outer_diameter", true, kPositive);
    std::optional<double> wt = numberKey(s, "wall_thickness", true, kPositive);
    if (od && wt && !(*wt < *od / 2)) {
      Field f = field(s, "wall_thickness");
      report(f, "must be less than outer_diameter/2 (" + formatNumber(*od / 2, 4) + ") but is " +
                    valueText(f, *wt));
    }
    std::optional<double> E = numberKey(s, "youngs_modulus", true, kPositive);
    std::optional<double> nu = numberKey(s, "poisson_ratio", true, Range{0.0, false, 0.5, true});
    std::optional<double> rho = numberKey(s, "density", true, kNonNegative);
    spec.outerDiameter = od.value_or(0);
    spec.wallThickness = wt.value_or(0);
    spec.youngsModulus = E.value_or(0);
    spec.poissonRatio = nu.value_or(0);
    spec.density = rho.value_or(0);
    spec.EA = numberKey(s, "EA", false, kPositive).value_or(0);
    spec.EI = numberKey(s, "EI", false, kPositive).value_or(0);
    spec.GJ = numberKey(s, "GJ", false, kPositive).value_or(0);
    spec.massPerLength = numberKey(s, "mass_per_length", false, kNonNegative).value_or(0);
    spec.contentsDensity = numberKey(s, "contents_density", false, kNonNegative).value_or(0);
    Field cable = field(s, "cable");
    if (cable.present)
      if (std::optional<bool> v = boolean(cable)) spec.cable = *v;
    scene.sections.push_back(spec);
  }
}

void Reader::readLines(const Field& top, Scene& scene) {
  Field list = required(top, "lines");
  if (!list.present || !expectList(list, "a list of lines", false)) return;
  if (list.node.size() == 0) report(list, "must list at least one line");
  std::map<std::string, YAML::Mark> names;
  for (const Field& l : items(list)) {
    if (!expectMap(l, "a map of line keys", false)) continue;
    checkKeys(l, keyNames(lineKeys()));
    LineSpec spec;
    if (std::optional<std::string> name = uniqueName(l, names, "line")) {
      spec.name = *name;
      if (name->find('.') != std::string::npos) {
        report(field(l, "name"),
               "must not contain '.' (node sets are named <line>.start, ...) but "
               "is '" +
                   *name + "'");
      } else if (!contains(lineNames_, *name)) {
        lineNames_.push_back(*name);
        for (const char* suffix : {".start", ".end", ".all"}) nodeSets_.push_back(*name + suffix);
      }
    }
    Field startField = required(l, "start");
    Field endField = required(l, "end");
    std::optional<Eigen::Vector3d> start, end;
    if (startField.present) start = vector3(startField);
    if (endField.present) end = vector3(endField);
    if (start) spec.start = *start;
    if (end) spec.end = *end;
    // The line's length, or 0 when it is unknown (a bad start/end, already reported).
    double lineLength = 0;
    if (start && end) {
      lineLength = (*end - *start).norm();
      if (!(lineLength > 0)) {
        report(endField, "must differ from start (the line would have zero length)");
        lineLength = 0;
      }
    }

    Field segments = field(l, "segments");
    if (segments.present) {
      for (const char* key : {"section", "elements", "element_lengths"})
        if (field(l, key).present)
          report(field(l, key), "give either segments, or section with elements or "
                                "element_lengths, not both");
      readSegments(segments, lineLength, spec);
    } else {
      if (std::optional<std::string> s = sectionName(required(l, "section"))) spec.section = *s;
      Field elements = field(l, "elements");
      Field lengths = field(l, "element_lengths");
      if (elements.present && lengths.present) {
        report(lengths, "give either elements or element_lengths, not both");
      } else if (!elements.present && !lengths.present) {
        report(l.mark, childPath(l.path, "elements"),
               "required key is missing (give elements: N or element_lengths: [...])");
      } else if (elements.present) {
        std::optional<long long> n = integer(elements, 1, kMaxElementsPerLine);
        if (n && lineLength > 0) spec.elementLengths.assign(static_cast<size_t>(*n), lineLength / *n);
      } else if (expectList(lengths, "a list of element lengths", false)) {
        if (lengths.node.size() == 0) report(lengths, "must list at least one element length");
        std::vector<double> values;
        bool ok = true;
        for (const Field& entry : items(lengths)) {
          std::optional<double> v = number(entry);
          if (v && !(*v > 0)) {
            report(entry, "must be > 0 (a zero-length element) but is " + valueText(entry, *v));
            v.reset();
          }
          if (v)
            values.push_back(*v);
          else
            ok = false;
        }
        if (ok && !values.empty()) {
          double sum = 0;
          for (double v : values) sum += v;
          if (lineLength > 0 && std::fabs(sum - lineLength) > 1e-9 * lineLength)
            report(lengths, "element lengths sum to " + formatNumber(sum, 12) +
                                " but the line is |end - start| = " + formatNumber(lineLength, 12) +
                                " long");
          spec.elementLengths = values;
        }
      }
    }
    if (!spec.name.empty())
      lineNodeCount_[spec.name] = static_cast<long long>(spec.elementLengths.size()) + 1;
    scene.lines.push_back(spec);
  }
}

std::optional<std::string> Reader::sectionName(const Field& section) {
  if (!section.present) return std::nullopt;
  std::optional<std::string> s = string(section);
  if (!s || sectionNames_.count(*s)) return s;
  const std::vector<std::string> known(sectionNames_.begin(), sectionNames_.end());
  std::string message = "no section is named '" + *s + "'";
  const std::string guess = detail::closestMatch(*s, known);
  if (!guess.empty())
    message += "; did you mean '" + guess + "'?";
  else if (!known.empty())
    message += " (sections: " + joinStrings(known, ", ") + ")";
  report(section, message);
  return s;
}

void Reader::readSegments(const Field& list, double lineLength, LineSpec& spec) {
  if (!expectList(list, "a list of segments", false)) return;
  if (list.node.size() == 0) report(list, "must list at least one segment");
  std::map<std::string, YAML::Mark> names;
  double sum = 0;
  bool complete = true;
  for (const Field& f : items(list)) {
    if (!expectMap(f, "a map of segment keys", false)) {
      complete = false;
      continue;
    }
    checkKeys(f, keyNames(segmentKeys()));
    SegmentSpec segment;
    if (std::optional<std::string> name = uniqueName(f, names, "segment")) {
      segment.name = *name;
      if (name->find('.') != std::string::npos)
        report(field(f, "name"), "must not contain '.' but is '" + *name + "'");
      else if (!spec.name.empty()) {
        for (const char* suffix : {".start", ".end", ".all"})
          nodeSets_.push_back(spec.name + "." + *name + suffix);
        segmentNames_.push_back(spec.name + "." + *name);
      }
    }
    const std::optional<std::string> section = sectionName(required(f, "section"));
    const std::optional<double> length = numberKey(f, "length", true, kPositive);
    std::optional<long long> n;
    Field elements = required(f, "elements");
    if (elements.present) n = integer(elements, 1, kMaxElementsPerLine);
    if (!section || !length || !n) {
      complete = false;
      continue;
    }
    segment.firstElement = static_cast<int>(spec.elementLengths.size());
    segment.elementCount = static_cast<int>(*n);
    spec.elementLengths.insert(spec.elementLengths.end(), static_cast<size_t>(*n), *length / *n);
    spec.elementSections.insert(spec.elementSections.end(), static_cast<size_t>(*n), *section);
    spec.segments.push_back(segment);
    sum += *length;
  }
  if (complete && lineLength > 0 && std::fabs(sum - lineLength) > 1e-9 * lineLength)
    report(list, "segment lengths sum to " + formatNumber(sum, 12) + " but the line is |end - start| = " +
                     formatNumber(lineLength, 12) + " long");
}

std::optional<std::string> Reader::segmentName(const Field& f) {
  std::optional<std::string> name = string(f);
  if (!name || contains(segmentNames_, *name)) return name;
  std::string message = "no segment is named '" + *name + "'";
  const std::string guess = detail::closestMatch(*name, segmentNames_);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  message += segmentNames_.empty() ? " (no line has segments)"
                                   : " (segments: " + joinStrings(segmentNames_, ", ") + ")";
  report(f, message);
  return std::nullopt;
}

void Reader::readInstallationKeys(const Field& s, StageSpec& stage) {
  const bool dynamic = stage.type == "dynamic";
  Field winch = field(s, "winch");
  if (winch.present && expectMap(winch, "a map (segment, pay_out or speed)", false)) {
    checkKeys(winch, {"segment", "pay_out", "speed", "ramp"});
    WinchSpec w;
    Field segment = required(winch, "segment");
    if (segment.present)
      if (std::optional<std::string> name = segmentName(segment)) w.segment = *name;
    Field payOut = field(winch, "pay_out"), speed = field(winch, "speed");
    if (payOut.present == speed.present) {
      report(winch, "give one of pay_out (m over the stage) and speed (m/s)");
    } else if (speed.present && !dynamic) {
      report(speed, "is for dynamic stages; give pay_out (m over the stage) in a static one");
    } else if (speed.present) {
      if (std::optional<double> v = number(speed, Range{})) {
        w.speed = *v;
        w.bySpeed = true;
      }
    } else if (std::optional<double> v = number(payOut, Range{})) {
      w.payOut = *v;
    }
    Field ramp = field(winch, "ramp");
    if (ramp.present && !w.bySpeed)
      report(ramp, "goes with speed (m/s), not with pay_out");
    else if (ramp.present)
      if (std::optional<double> v = number(ramp, Range{0.0, false, kInf, false})) w.ramp = *v;
    stage.winch = w;
  }
  Field release = field(s, "release");
  if (release.present && expectList(release, "a list of segments", true))
    for (const Field& entry : items(release))
      if (std::optional<std::string> name = segmentName(entry)) stage.release.push_back(*name);
  // A released segment is gone for the rest of the sequence: no winch can pay it out.
  if (stage.winch && !stage.winch->segment.empty()) {
    bool gone = contains(stage.release, stage.winch->segment);
    for (const StageSpec& earlier : scene_->stages) gone = gone || contains(earlier.release, stage.winch->segment);
    if (gone) report(winch, "segment '" + stage.winch->segment + "' is released by then");
  }
  Field off = field(s, "inactive_modules");
  if (off.present && expectList(off, "a list of module names", true))
    for (const Field& entry : items(off))
      if (std::optional<std::string> name = string(entry)) {
        bool named = false;
        std::vector<std::string> names;
        for (const auto& m : scene_->modules) {
          named = named || m.first == *name;
          names.push_back(m.first);
        }
        if (named && (*name == "waves" || *name == "vessel"))
          report(entry, "the sea and the vessel belong to the whole scene; they cannot sit a stage out");
        else if (named && *name == "beam")
          report(entry, "the beam is the pipe itself; it cannot sit a stage out");
        else if (named)
          stage.inactiveModules.push_back(*name);
        else
          report(entry, "the scene has no module '" + *name + "' (modules: " + joinStrings(names, ", ") + ")");
      }
  Field speed = field(s, "vessel_speed");
  if (speed.present) {
    bool vessel = false;
    for (const auto& m : scene_->modules) vessel = vessel || m.first == "vessel";
    if (!vessel) report(speed, "needs the vessel module (modules.vessel)");
    if (std::optional<double> v = number(speed, Range{})) stage.vesselSpeed = *v;
  }
  Field stop = field(s, "stop_when");
  if (stop.present && dynamic && expectMap(stop, "a map (node, z_below or z_above)", false)) {
    checkKeys(stop, {"node", "z_below", "z_above"});
    StopCondition c;
    Field node = required(stop, "node");
    if (node.present) c.node = nodeSet(node);
    Field below = field(stop, "z_below"), above = field(stop, "z_above");
    if (below.present == above.present) {
      report(stop, "give one of z_below and z_above (m)");
    } else if (std::optional<double> z = number(below.present ? below : above, Range{})) {
      c.height = *z;
      c.below = below.present;
    }
    stage.stopWhen = c;
  }
}

void Reader::readModules(const Field& top, Scene& scene) {
  Field modules = required(top, "modules");
  if (!modules.present || !expectMap(modules, "a map of module names to parameter maps", true))
    return;
  modulesKnown_ = true;
  std::vector<std::string> known;
  for (const ModuleInfo& info : catalogue_) known.push_back(info.name);

  std::map<std::string, ModuleParameters> parsed;
  std::map<std::string, YAML::Mark> seen;
  if (modules.node.IsMap()) {
    for (auto it = modules.node.begin(); it != modules.node.end(); ++it) {
      const YAML::Node key = it->first;  // a copy: it-> points into a temporary
      if (!key.IsScalar()) {
        report(key.Mark(), modules.path,
               "module names must be plain names, but one is " + describe(key));
        continue;
      }
      const std::string name = key.Scalar();
      const std::string path = childPath(modules.path, name);
      auto previous = seen.find(name);
      if (previous != seen.end()) {
        report(key.Mark(), path,
               "module listed twice (first at " + lineColumn(previous->second) +
                   "; this one is ignored)");
        continue;
      }
      seen.emplace(name, key.Mark());
      const ModuleInfo* info = nullptr;
      for (const ModuleInfo& candidate : catalogue_)
        if (candidate.name == name) info = &candidate;
      if (!info) {
        std::string message = "unknown module";
        const std::string guess = detail::closestMatch(name, known);
        if (!guess.empty()) message += "; did you mean '" + guess + "'?";
        const std::vector<std::string> hints = elsewhereHints(name, "modules");
        if (!hints.empty()) message += "; '" + name + "' is " + joinStrings(hints, " and ");
        if (guess.empty()) message += " (known modules: " + joinStrings(known, ", ") + ")";
        report(key.Mark(), path, message);
        continue;
      }
      Field block;
      block.node.reset(it->second);
      block.mark = it->second.IsNull() ? key.Mark() : it->second.Mark();
      block.path = path;
      block.present = true;
      if (!expectMap(block, "a map of the module's parameters ({} for none)", true)) continue;
      parsed.emplace(name, readModuleBlock(*info, block));
    }
  }
  for (const ModuleInfo& info : catalogue_) {
    auto it = parsed.find(info.name);
    if (it == parsed.end()) continue;
    scene.modules.emplace_back(info.name, it->second);
    sceneModules_.push_back(&info);
  }
}

ModuleParameters Reader::readModuleBlock(const ModuleInfo& info, const Field& block) {
  ModuleParameters out;
  std::vector<std::string> names;
  for (const ParameterSpec& spec : info.parameters) names.push_back(spec.name);
  checkKeys(block, names, "module '" + info.name + "' takes no parameters");
  for (const ParameterSpec& spec : info.parameters) {
    Field f = field(block, spec.name);
    if (!f.present) {
      if (spec.required) {
        report(block.mark, f.path, "required key is missing");
      } else if (const double* d = std::get_if<double>(&spec.defaultValue)) {
        out.set(spec.name, *d);
      } else if (const bool* b = std::get_if<bool>(&spec.defaultValue)) {
        out.set(spec.name, *b);
      } else if (const std::string* s = std::get_if<std::string>(&spec.defaultValue)) {
        out.set(spec.name, *s);
      }
      continue;
    }
    const Range range = rangeOf(spec);
    switch (spec.kind) {
      case ParameterKind::Number:
        if (std::optional<double> v = number(f, range)) out.set(spec.name, *v);
        break;
      case ParameterKind::Vector3:
        if (std::optional<Eigen::Vector3d> v = vector3(f, range)) out.set(spec.name, *v);
        break;
      case ParameterKind::Boolean:
        if (std::optional<bool> v = boolean(f)) out.set(spec.name, *v);
        break;
      case ParameterKind::String:
        if (std::optional<std::string> v = string(f))
          if (checkChoice(f, *v, spec.choices)) out.set(spec.name, *v);
        break;
      case ParameterKind::File:
        if (std::optional<std::string> v = string(f)) {
          const std::filesystem::path given(*v);
          const std::string resolved =
              given.is_absolute() ? *v : (std::filesystem::path(path_).parent_path() / given).string();
          if (std::ifstream(resolved).good())
            out.set(spec.name, resolved);
          else
            report(f, "cannot open file '" + resolved + "'");
        }
        break;
      case ParameterKind::NumberList:
        if (std::optional<std::vector<double>> v = numberList(f, range)) out.set(spec.name, *v);
        break;
      case ParameterKind::StringList:
        if (std::optional<std::vector<std::string>> v = stringList(f)) {
          bool ok = true;
          const std::vector<Field> entries = items(f);
          for (size_t i = 0; i < v->size(); ++i)
            ok = checkChoice(entries[i], (*v)[i], spec.choices) && ok;
          if (ok) out.set(spec.name, *v);
        }
        break;
    }
  }
  return out;
}

void Reader::readSolver(const Field& top, Scene& scene) {
  Field solver = field(top, "solver");
  if (!solver.present || !expectMap(solver, "a map of solver settings", true)) return;
  checkKeys(solver, keyNames(solverKeys()));
  NewtonSettings& s = scene.solver;
  Field linear = field(solver, "linear_solver");
  if (linear.present)
    if (std::optional<std::string> v = string(linear))
      if (checkChoice(linear, *v, linearSolverNames())) s.linearSolver = *v;
  Field iterations = field(solver, "max_iterations");
  if (iterations.present)
    if (std::optional<long long> v = integer(iterations, 1)) s.maxIterations = static_cast<int>(*v);
  if (std::optional<double> v = numberKey(solver, "relative_update_tolerance", false, kPositive))
    s.relativeUpdateTolerance = *v;
  if (std::optional<double> v = numberKey(solver, "residual_tolerance", false, kPositive))
    s.residualTolerance = *v;
  Field newton = field(solver, "newton");
  if (newton.present)
    if (std::optional<std::string> v = string(newton))
      if (checkChoice(newton, *v, {"full", "modified"})) s.modifiedNewton = *v == "modified";
  Field fallback = field(solver, "line_search_fallback");
  if (fallback.present)
    if (std::optional<bool> v = boolean(fallback)) s.lineSearchFallback = *v;
}

void Reader::readOutput(const Field& top, Scene& scene) {
  Field output = field(top, "output");
  if (!output.present || !expectMap(output, "a map of output settings", true)) return;
  checkKeys(output, keyNames(outputKeys()));
  Field csv = field(output, "csv");
  if (csv.present)
    if (std::optional<bool> v = boolean(csv)) scene.output.csv = *v;
  Field vtk = field(output, "vtk");
  if (vtk.present)
    if (std::optional<bool> v = boolean(vtk)) scene.output.vtk = *v;
}

void Reader::readStages(const Field& top, Scene& scene) {
  Field list = required(top, "stages");
  if (!list.present || !expectList(list, "a list of stages", false)) return;
  if (list.node.size() == 0) report(list, "must list at least one stage");
  std::map<std::string, YAML::Mark> names;
  for (const Field& s : items(list)) {
    if (!expectMap(s, "a map of stage keys", false)) continue;
    checkKeys(s, keyNames(stageKeys()));
    StageSpec stage;
    if (std::optional<std::string> name = uniqueName(s, names, "stage")) stage.name = *name;
    Field type = field(s, "type");
    if (type.present)
      if (std::optional<std::string> v = string(type))
        if (checkChoice(type, *v, {"static", "dynamic"})) stage.type = *v;
    // Keys of the other kind of stage are errors, not silently ignored.
    const bool dynamic = stage.type == "dynamic";
    for (const char* key : {"duration", "time_step", "alpha", "output_every", "history", "mass",
                            "rayleigh_damping", "checkpoint_every", "checkpoint_interval",
                            "stop_when"}) {
      Field f = field(s, key);
      if (f.present && !dynamic)
        report(f, std::string("is a key of dynamic stages; this stage is static"));
    }
    if (dynamic) {
      if (field(s, "load_steps").present)
        report(field(s, "load_steps"), "is a key of static stages; this stage is dynamic");
      stage.duration = numberKey(s, "duration", true, kPositive).value_or(0);
      stage.timeStep = numberKey(s, "time_step", true, kPositive).value_or(0);
      stage.alpha = numberKey(s, "alpha", false, Range{-1.0 / 3.0, false, 0.0, false}).value_or(-0.05);
      Field history = field(s, "history");
      if (history.present && expectList(history, "a list of node sets", true))
        for (const Field& entry : items(history)) stage.history.push_back(nodeSet(entry));
      Field every = field(s, "output_every");
      if (every.present)
        if (std::optional<long long> n = integer(every, 1, 1000000000LL))
          stage.outputEvery = static_cast<int>(*n);
      Field checkpoints = field(s, "checkpoint_every");
      if (checkpoints.present)
        if (std::optional<long long> n = integer(checkpoints, 1, 1000000000LL))
          stage.checkpointEvery = static_cast<int>(*n);
      stage.checkpointInterval = numberKey(s, "checkpoint_interval", false, kPositive).value_or(0);
      Field mass = field(s, "mass");
      if (mass.present)
        if (std::optional<std::string> v = string(mass))
          if (checkChoice(mass, *v, {"lumped", "consistent"})) stage.consistentMass = *v == "consistent";
      Field rayleigh = field(s, "rayleigh_damping");
      if (rayleigh.present)
        if (std::optional<std::vector<double>> v = numberList(rayleigh, Range{0.0, false, kInf, false})) {
          if (v->size() != 2) {
            report(rayleigh, "needs two numbers, [a0, a1]");
          } else {
            stage.rayleighMass = (*v)[0];
            stage.rayleighStiffness = (*v)[1];
          }
        }
    }
    Field steps = field(s, "load_steps");
    if (steps.present) {
      if (std::optional<std::vector<double>> factors = readLoadSteps(steps))
        stage.loadFactors = *factors;
    } else {
      stage.loadFactors = {1.0};
    }
    readInstallationKeys(s, stage);
    Field bcs = field(s, "boundary_conditions");
    if (bcs.present && expectList(bcs, "a list of boundary conditions", true))
      for (const Field& bc : items(bcs)) readBoundaryCondition(bc, stage);
    Field loads = field(s, "loads");
    if (loads.present && expectList(loads, "a list of loads", true))
      for (const Field& load : items(loads)) readLoad(load, stage);
    scene.stages.push_back(stage);
  }
}

std::optional<std::vector<double>> Reader::readLoadSteps(const Field& f) {
  if (f.node.IsScalar()) {
    std::optional<long long> n = integer(f, 1, kMaxLoadSteps);
    if (!n) return std::nullopt;
    std::vector<double> factors;
    for (long long i = 1; i <= *n; ++i) factors.push_back(static_cast<double>(i) / *n);
    factors.back() = 1.0;
    return factors;
  }
  if (!f.node.IsSequence()) {
    report(f, "must be a number of steps or a list of load factors but is " + describe(f.node));
    return std::nullopt;
  }
  if (f.node.size() == 0) {
    report(f, "must list at least one load factor");
    return std::nullopt;
  }
  std::optional<std::vector<double>> factors = numberList(f, Range{0.0, true, 1.0, false});
  if (!factors) return std::nullopt;
  const std::vector<Field> entries = items(f);
  bool ok = true;
  for (size_t i = 1; i < factors->size(); ++i)
    if (!((*factors)[i] > (*factors)[i - 1])) {
      report(entries[i], "load factors must increase, but " + valueText(entries[i], (*factors)[i]) +
                             " follows " + valueText(entries[i - 1], (*factors)[i - 1]));
      ok = false;
    }
  if (factors->back() != 1.0) {
    report(entries.back(),
           "the last load factor must be 1 but is " + valueText(entries.back(), factors->back()));
    ok = false;
  }
  if (!ok) return std::nullopt;
  return factors;
}

NodeRef Reader::readNodeRef(const Field& map) {
  NodeRef ref;
  Field node = required(map, "node");
  if (!node.present) return ref;
  return nodeSet(node);
}

NodeRef Reader::nodeSet(const Field& node) {
  NodeRef ref;
  ref.where = where(node.mark);
  std::optional<std::string> set = string(node);
  if (!set) return ref;
  ref.set = *set;
  if (contains(nodeSets_, *set)) return ref;
  // <line>.node<k>: the k-th node of a line, 0 at its start.
  const size_t dot = set->find(".node");
  if (dot != std::string::npos) {
    const auto count = lineNodeCount_.find(set->substr(0, dot));
    const std::string digits = set->substr(dot + 5);
    if (count != lineNodeCount_.end() && !digits.empty() &&
        digits.find_first_not_of("0123456789") == std::string::npos) {
      if (digits.size() < 10 && std::stoll(digits) < count->second) return ref;
      report(node, "line '" + count->first + "' has nodes node0 to node" +
                       std::to_string(count->second - 1) + ", not '" + *set + "'");
      return ref;
    }
  }
  std::string message = "node set '" + *set + "' does not exist";
  const std::string guess = detail::closestMatch(*set, nodeSets_);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  message += " (node sets are <line>.start, <line>.end, <line>.all and <line>.node<k>";
  if (!lineNames_.empty()) message += "; lines: " + joinStrings(lineNames_, ", ");
  message += ")";
  report(node, message);
  return ref;
}

void Reader::readBoundaryCondition(const Field& f, StageSpec& stage) {
  if (!expectMap(f, "a map (node, fix, displacement, rotation)", false)) return;
  checkKeys(f, keyNames(boundaryConditionKeys()));
  BoundaryConditionSpec bc;
  bc.node = readNodeRef(f);

  Field fix = field(f, "fix");
  Field displacement = field(f, "displacement");
  Field rotation = field(f, "rotation");
  if (fix.present) {
    if (fix.node.IsScalar() && fix.node.Scalar() == "all") {
      bc.fixed.fill(true);
    } else if (fix.node.IsSequence()) {
      if (fix.node.size() == 0) report(fix, "must name at least one dof (or leave fix out)");
      std::set<std::string> seen;
      for (const Field& entry : items(fix)) {
        std::optional<std::string> dof = string(entry);
        if (!dof) continue;
        const auto at = std::find(dofNames().begin(), dofNames().end(), *dof);
        if (at == dofNames().end()) {
          std::string message = "unknown dof '" + *dof + "'";
          const std::string guess = detail::closestMatch(*dof, dofNames());
          if (!guess.empty()) message += "; did you mean '" + guess + "'?";
          message += " (dofs: x, y, z, rx, ry, rz)";
          report(entry, message);
        } else if (!seen.insert(*dof).second) {
          report(entry, "dof '" + *dof + "' is listed twice");
        } else {
          bc.fixed[static_cast<size_t>(at - dofNames().begin())] = true;
        }
      }
    } else {
      std::string message =
          "must be \"all\" or a list of dofs from x, y, z, rx, ry, rz but is " + describe(fix.node);
      if (fix.node.IsScalar() && contains(dofNames(), fix.node.Scalar()))
        message += " (write [" + fix.node.Scalar() + "] for one dof)";
      report(fix, message);
    }
  }
  if (displacement.present) {
    bc.displacement = vector3(displacement);
    std::vector<std::string> both;
    for (int i = 0; i < 3; ++i)
      if (bc.fixed[static_cast<size_t>(i)]) both.push_back(dofNames()[static_cast<size_t>(i)]);
    if (!both.empty())
      report(displacement, "conflicts with fix: " + joinStrings(both, ", ") +
                               " cannot be both held and displaced");
  }
  if (rotation.present) {
    bc.rotation = vector3(rotation);
    std::vector<std::string> both;
    for (int i = 3; i < 6; ++i)
      if (bc.fixed[static_cast<size_t>(i)]) both.push_back(dofNames()[static_cast<size_t>(i)]);
    if (!both.empty())
      report(rotation,
             "conflicts with fix: " + joinStrings(both, ", ") + " cannot be both held and rotated");
  }
  Field follow = field(f, "follow_vessel");
  if (follow.present)
    if (std::optional<bool> v = boolean(follow)) {
      bc.followVessel = *v;
      if (*v && !moduleNamed("vessel"))
        report(follow, "needs the `vessel` module, which `modules:` does not name");
      if (*v && (displacement.present || bc.fixed[0] || bc.fixed[1] || bc.fixed[2]))
        report(follow, "conflicts with displacement or a fixed translation of the same nodes");
    }
  if (!fix.present && !displacement.present && !rotation.present && !bc.followVessel)
    report(f, "does nothing: give fix, displacement, rotation or follow_vessel");
  stage.boundaryConditions.push_back(bc);
}

void Reader::readLoad(const Field& f, StageSpec& stage) {
  if (!expectMap(f, "a map (node, force, moment, follower)", false)) return;
  checkKeys(f, keyNames(loadKeys()));
  NodalLoadSpec load;
  load.node = readNodeRef(f);
  Field force = field(f, "force");
  Field moment = field(f, "moment");
  if (force.present)
    if (std::optional<Eigen::Vector3d> v = vector3(force)) load.force = *v;
  if (moment.present)
    if (std::optional<Eigen::Vector3d> v = vector3(moment)) load.moment = *v;
  Field follower = field(f, "follower");
  if (follower.present)
    if (std::optional<bool> v = boolean(follower)) load.follower = *v;
  if (!force.present && !moment.present) report(f, "does nothing: give force, moment or both");
  stage.loads.push_back(load);
}

// An environment key is an effect's input: setting it without the effect is an error.
void Reader::checkEnvironmentUse() {
  if (!modulesKnown_) return;
  for (const auto& [key, mark] : environmentSet_) {
    bool used = false;
    for (const ModuleInfo* info : sceneModules_)
      if (contains(info->environmentKeys, key)) used = true;
    if (used) continue;
    std::vector<std::string> readers;
    for (const ModuleInfo& info : catalogue_)
      if (contains(info.environmentKeys, key)) readers.push_back(info.name);
    report(mark, "environment." + key,
           "is set but no module in `modules:` uses it (" +
               (readers.empty() ? std::string("no module reads it yet")
                                : "modules that do: " + joinStrings(readers, ", ")) +
               ")");
  }
}

YAML::Node loadYaml(const std::string& text, const std::string& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    const int column = e.mark.is_null() ? 1 : e.mark.column + 1;
    throw SceneError({path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                      ": YAML syntax error: " + e.msg});
  }
}

// --- reference text -----------------------------------------------------------------------------

// `text` as lines of at most `width` characters, each starting with `indent`.
std::string wrap(const std::string& text, const std::string& indent, size_t width = 100) {
  std::istringstream words(text);
  std::string out, line, word;
  while (words >> word) {
    if (!line.empty() && indent.size() + line.size() + 1 + word.size() > width) {
      out += indent + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += indent + line + "\n";
  return out;
}

void appendKeys(std::ostringstream& out, const std::vector<KeyDoc>& keys,
                const std::string& indent) {
  for (const KeyDoc& key : keys) {
    std::string head = indent + key.name;
    if (head.size() < 28) head.resize(28, ' ');
    out << head << "  " << key.type << "\n" << wrap(key.doc, indent + "    ");
  }
}

std::string defaultText(const ParameterSpec& spec) {
  if (const double* d = std::get_if<double>(&spec.defaultValue)) return formatNumber(*d);
  if (const bool* b = std::get_if<bool>(&spec.defaultValue)) return *b ? "true" : "false";
  if (const std::string* s = std::get_if<std::string>(&spec.defaultValue)) return "\"" + *s + "\"";
  return "";
}

}  // namespace

// ------------------------------------------------------------------------------------------------

namespace detail {

int editDistance(const std::string& a0, const std::string& b0) {
  const std::string a = lowercase(a0), b = lowercase(b0);
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = lowercase(word);
  int best = INT_MAX;
  std::string bestName;
  for (const std::string& candidate : candidates) {
    const std::string c = lowercase(candidate);
    const int d = editDistance(w, c);
    int score = INT_MAX;
    // A distance as large as the word itself is no resemblance ("q" vs "x").
    if (d <= 2 && d < static_cast<int>(w.size()))
      score = d;
    else if (w.size() >= 2 && c.size() >= 2 && (startsWith(c, w) || startsWith(w, c)))
      score = 3;
    if (score < best) {
      best = score;
      bestName = candidate;
    }
  }
  return bestName;
}

Scene parseSceneWithCatalogue(const std::string& text, const std::string& path,
                              const std::vector<ModuleInfo>& catalogue) {
  const YAML::Node root = loadYaml(text, path);
  Reader reader(path, catalogue);
  Scene scene;
  try {
    scene = reader.read(root);
  } catch (const YAML::Exception& e) {
    // Not expected: the reader only walks nodes it has checked. Reported rather than let escape.
    reader.report(e.mark, "", std::string("internal error while reading the scene: ") + e.what());
  }
  std::vector<std::string> problems = reader.problems();
  if (!problems.empty()) throw SceneError(std::move(problems));
  // The scene is its text and the files it names (an RAO table): a checkpoint records both.
  std::string content = text;
  for (const auto& [name, parameters] : scene.modules)
    for (const ModuleInfo& info : catalogue)
      if (info.name == name)
        for (const ParameterSpec& spec : info.parameters)
          if (spec.kind == ParameterKind::File && parameters.has(spec.name)) {
            std::ifstream file(parameters.string(spec.name), std::ios::binary);
            content += std::string(std::istreambuf_iterator<char>(file), {});
          }
  scene.hash = fnv1aHex(content);
  return scene;
}

std::string sceneReferenceWithCatalogue(const std::vector<ModuleInfo>& catalogue) {
  std::ostringstream out;
  out << "PIPELAY SCENE FILES\n\n"
         "A scene is a YAML file in SI units (m, kg, s, N, Pa, rad); z is up. Every problem in it "
         "is\n"
         "reported as file:line:column: key.path: message before anything is built. Unknown keys\n"
         "are errors, not ignored.\n\n";
  out << "TOP-LEVEL KEYS\n";
  appendKeys(out, topKeys(), "  ");

  out << "\nenvironment:\n";
  for (const KeyDoc& key : environmentKeys()) {
    KeyDoc withReaders = key;
    std::vector<std::string> readers;
    for (const ModuleInfo& info : catalogue)
      if (contains(info.environmentKeys, key.name)) readers.push_back(info.name);
    withReaders.doc +=
        " Read by: " +
        (readers.empty() ? std::string("no module yet") : joinStrings(readers, ", ")) + ".";
    appendKeys(out, {withReaders}, "  ");
  }

  out << "\nsections: (each entry)\n";
  appendKeys(out, sectionKeys(), "  ");
  out << "\nlines: (each entry)\n";
  appendKeys(out, lineKeys(), "  ");
  out << "\n  segments: (each entry)\n";
  appendKeys(out, segmentKeys(), "    ");
  out << "\nsolver:\n";
  appendKeys(out, solverKeys(), "  ");
  out << "\noutput:\n";
  appendKeys(out, outputKeys(), "  ");
  out << "\nstages: (each entry)\n";
  appendKeys(out, stageKeys(), "  ");
  out << "\n  boundary_conditions: (each entry; at least one of fix, displacement, rotation)\n";
  appendKeys(out, boundaryConditionKeys(), "    ");
  out << "\n  loads: (each entry; at least one of force, moment)\n";
  appendKeys(out, loadKeys(), "    ");

  out << "\nMODULES (keys of `modules:`, in the order they are assembled)\n";
  for (const ModuleInfo& info : catalogue) {
    out << "\n  " << info.name << "\n" << wrap(info.doc, "    ");
    if (!info.environmentKeys.empty())
      out << "    Reads environment: " << joinStrings(info.environmentKeys, ", ") << "\n";
    if (info.parameters.empty()) {
      out << "    Parameters: none (write `" << info.name << ": {}`)\n";
      continue;
    }
    out << "    Parameters:\n";
    for (const ParameterSpec& spec : info.parameters) {
      std::string type = kindName(spec.kind);
      if (spec.required) {
        type += ", required";
      } else {
        const std::string d = defaultText(spec);
        type += d.empty() ? ", optional" : ", default " + d;
      }
      if (spec.kind == ParameterKind::Number || spec.kind == ParameterKind::Vector3 ||
          spec.kind == ParameterKind::NumberList) {
        const std::string range =
            rangeText(spec.minimum, spec.minimumExclusive, spec.maximum, false);
        if (!range.empty())
          type += spec.kind == ParameterKind::Number ? ", " + range : ", each " + range;
      }
      if (!spec.choices.empty()) type += ", one of: " + joinStrings(spec.choices, ", ");
      appendKeys(out, {{spec.name, type, spec.doc}}, "      ");
    }
  }
  return out.str();
}

}  // namespace detail

SceneError::SceneError(std::vector<std::string> problems)
    : std::runtime_error(joinStrings(problems, "\n")), problems_(std::move(problems)) {}

Scene parseScene(const std::string& text, const std::string& path) {
  return detail::parseSceneWithCatalogue(text, path, moduleCatalogue());
}

Scene readScene(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw SceneError({path + ": cannot open the scene file"});
  std::ostringstream text;
  text << file.rdbuf();
  return parseScene(text.str(), path);
}

std::string sceneReference() { return detail::sceneReferenceWithCatalogue(moduleCatalogue()); }

}  // namespace pipelay
