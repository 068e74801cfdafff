// Plugins load from the build folder and say what is missing.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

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

}  // namespace
}  // namespace pipelay
