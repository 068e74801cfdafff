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
  folders.push_back(PIPELAY_PLUGIN_DIR);
  return folders;
}

void* load(const std::string& library) {
  std::string tried;
  for (const std::filesystem::path& folder : pluginFolders()) {
    const std::filesystem::path path = folder / library;
    if (!std::filesystem::exists(path)) {
      tried += " " + path.string() + " (missing)";
      continue;
    }
    if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) return handle;
    tried += " " + path.string() + " (" + dlerror() + ")";
  }
  throw std::runtime_error("pipelay: cannot load its plugin " + library + ":" + tried);
}

}  // namespace

void* pluginSymbol(const std::string& library, const std::string& symbol) {
  static std::mutex mutex;
  static std::map<std::string, void*> handles;  // never closed: their code may be running
  std::lock_guard<std::mutex> lock(mutex);
  void*& handle = handles[library];
  if (!handle) handle = load(library);
  dlerror();
  void* address = dlsym(handle, symbol.c_str());
  if (!address)
    throw std::runtime_error("pipelay: plugin " + library + " has no " + symbol);
  return address;
}

}  // namespace pipelay
