#include "plugins/plugin_library.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace pipelay {

namespace {

// Whether `inner` is `outer` or inside it, symbolic links resolved (/proc/self/exe gives the
// program's resolved path; the build folder is the path CMake was given).
bool within(const std::filesystem::path& inner, const std::filesystem::path& outer) {
  std::error_code innerError, outerError;
  const std::filesystem::path a = std::filesystem::weakly_canonical(inner, innerError);
  const std::filesystem::path b = std::filesystem::weakly_canonical(outer, outerError);
  if (innerError || outerError) return false;
  const std::filesystem::path relative = a.lexically_relative(b);
  return !relative.empty() && *relative.begin() != "..";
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

std::vector<std::filesystem::path> pluginFolders(const std::filesystem::path& program,
                                                 const std::filesystem::path& build) {
  std::vector<std::filesystem::path> folders{program.parent_path()};
  // Inside the build folder, and not in it directly (the folder already listed).
  if (within(program, build) && !within(build, folders.front())) folders.push_back(build);
  return folders;
}

std::string pluginPath(const std::string& library) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  // Without /proc (a sandbox), where the program is is unknown: the build folder alone.
  const std::vector<std::filesystem::path> search =
      error ? std::vector<std::filesystem::path>{PIPELAY_PLUGIN_DIR} : pluginFolders(self, PIPELAY_PLUGIN_DIR);
  std::string folders;
  for (const std::filesystem::path& folder : search) {
    const std::filesystem::path path = folder / library;
    if (std::filesystem::exists(path)) return path.string();
    folders += (folders.empty() ? "" : " or ") + folder.string();
  }
  const bool copied = !error && !within(self, PIPELAY_PLUGIN_DIR);
  throw std::runtime_error("cannot find the plugin " + library + " in " + folders +
                           (copied ? " (a pipelay outside its build folder " PIPELAY_PLUGIN_DIR
                                     " takes the plugins beside it: copy that build's "
                                     "libpipelay_*.so there too)"
                                   : ""));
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
