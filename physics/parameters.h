// How a physics module declares the scene keys it accepts (MOOSE's validParams, in small): the scene
// reader validates a module's block against this list before anything is built, and `pipelay --help`
// prints it. Values reach the module as plain C++ data, so physics code never sees YAML.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace pipelay {

// File: a path, relative to the scene file's folder unless absolute; the reader checks that it
// can be opened and stores the resolved path.
enum class ParameterKind { Number, Vector3, Boolean, String, NumberList, StringList, File };

struct ParameterSpec {
  std::string name;
  ParameterKind kind = ParameterKind::Number;
  std::string doc;
  bool required = false;
  // Only for optional Number/Boolean/String keys: the value used when the scene omits the key.
  std::variant<std::monostate, double, bool, std::string> defaultValue;
  double minimum = -std::numeric_limits<double>::infinity();  // Number (and list entries) bounds
  double maximum = std::numeric_limits<double>::infinity();
  bool minimumExclusive = false;  // true: value must be > minimum
  std::vector<std::string> choices;  // String: allowed values, when not empty
};

using ParameterValue = std::variant<double, Eigen::Vector3d, bool, std::string, std::vector<double>,
                                    std::vector<std::string>>;

// Validated values of one module's scene block, defaults filled in.
class ModuleParameters {
 public:
  void set(const std::string& name, ParameterValue value) { values_[name] = std::move(value); }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  double number(const std::string& name) const { return get<double>(name); }
  Eigen::Vector3d vector3(const std::string& name) const { return get<Eigen::Vector3d>(name); }
  bool boolean(const std::string& name) const { return get<bool>(name); }
  std::string string(const std::string& name) const { return get<std::string>(name); }
  std::vector<double> numbers(const std::string& name) const { return get<std::vector<double>>(name); }
  std::vector<std::string> strings(const std::string& name) const {
    return get<std::vector<std::string>>(name);
  }

 private:
  template <class T>
  T get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::logic_error("module parameter '" + name + "' was not set");
    return std::get<T>(it->second);
  }
  std::map<std::string, ParameterValue> values_;
};

}  // namespace pipelay
