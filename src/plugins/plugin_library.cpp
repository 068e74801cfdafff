#include "plugins/plugin_library.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace pipelay {

namespace {

// Where plugins are looked for: next to the program (an installed copy), then the build folder
// (tests and benchmarks run from its subfolders).
std::vector<std::filesystem::path> pluginFolders() {
  std::vector<std::filesystem::path> folders;
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) folders.push_back(self.parent_path());
  const std::filesystem::path build(PIPELAY_PLUGIN_DIR);
  if (folders.empty() || !std::filesystem::equivalent(folders.front(), build, error))
    folders.push_back(build);
  return folders;
}

struct Plugin {
  std::mutex loading;  // held while dlopen runs: other plugins load meanwhile
  void* handle = nullptr;  // never closed: its code may be running
};

Plugin& pluginEntry(const std::string& library) {
  static std::mutex mutex;
  static std::map<std::string, Plugin> plugins;
  std::lock_guard<std::mutex> lock(mutex);
  return plugins[library];  // std::map: the entry stays where it is
}

}  // namespace

std::string pluginPath(const std::string& library) {
  std::string folders;
  for (const std::filesystem::path& folder : pluginFolders()) {
    const std::filesystem::path path = folder / library;
    if (std::filesystem::exists(path)) return path.string();
    folders += (folders.empty() ? "" : " or ") + folder.string();
  }
  throw std::runtime_error("cannot find the plugin " + library + " in " + folders);
}

void* pluginSymbol(const std::string& library, const std::string& symbol) {
  Plugin& plugin = pluginEntry(library);
  std::lock_guard<std::mutex> lock(plugin.loading);
  if (!plugin.handle) {
    const std::string path = pluginPath(library);
    plugin.handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!plugin.handle) throw std::runtime_error("cannot load the plugin " + path + ": " + dlerror());
  }
  dlerror();
  void* address = dlsym(plugin.handle, symbol.c_str());
  if (!address) throw std::runtime_error("the plugin " + library + " has no " + symbol);
  return address;
}

}  // namespace pipelay
