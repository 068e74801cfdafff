// Plugins load from the build folder and say what is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugins/plugin_library.h"
#include "solver/optional/optional_solvers.h"

namespace pipelay {
namespace {

std::string messageOf(const std::string& library, const std::string& symbol) {
  try {
    pluginSymbol(library, symbol);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PluginLibrary, FindsTheOptionalSolversAndNamesWhatIsMissing) {
  EXPECT_NE(pluginSymbol(solver_detail::kOptionalSolversPlugin, solver_detail::kMakeOptionalSolver),
            nullptr);
  const std::string noLibrary = messageOf("libpipelay_no_such_plugin.so", "f");
  EXPECT_NE(noLibrary.find("libpipelay_no_such_plugin.so"), std::string::npos) << noLibrary;
  EXPECT_NE(noLibrary.find("cannot find"), std::string::npos) << noLibrary;
  const std::string noSymbol = messageOf(solver_detail::kOptionalSolversPlugin, "no_such_function");
  EXPECT_NE(noSymbol.find("no_such_function"), std::string::npos) << noSymbol;
}

// A program in the build folder (the tests, benchmarks) may take the build's plugins; one copied
// out of it only those beside it, which came with it.
TEST(PluginLibrary, OnlyProgramsInTheBuildFolderTakeItsPlugins) {
  using Folders = std::vector<std::filesystem::path>;
  const std::filesystem::path build = "/srv/pipelay/build";
  EXPECT_EQ(pluginFolders(build / "pipelay", build), Folders{build});
  EXPECT_EQ(pluginFolders(build / "tests" / "pipelay_tests", build), (Folders{build / "tests", build}));
  EXPECT_EQ(pluginFolders("/opt/bin/pipelay", build), Folders{"/opt/bin"});
  EXPECT_EQ(pluginFolders("/srv/pipelay/build2/pipelay", build), Folders{"/srv/pipelay/build2"});
}

}  // namespace
}  // namespace pipelay
