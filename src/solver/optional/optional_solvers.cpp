#include "solver/optional/optional_solvers.h"

#include <stdexcept>
#include <string>

#include <Thyra_Amesos2LinearOpWithSolveFactory_decl.hpp>
#include <Thyra_BelosLinearOpWithSolveFactory.hpp>

#include "solver/optional/ifpack2_preconditioner.h"

namespace pipelay {
namespace solver_detail {
namespace {

LowsFactory klu2() {
  auto klu2 = Teuchos::rcp(new Thyra::Amesos2LinearOpWithSolveFactory<double>(Thyra::Amesos2::KLU2));
  // Its solves read settings from its list: one must be set, even with the defaults.
  auto settings = Teuchos::rcp(new Teuchos::ParameterList("Amesos2"));
  settings->set("Solver Type", "KLU2");
  klu2->setParameterList(settings);
  return klu2;
}

LowsFactory gmres(int ranks, bool verbose) {
  auto belos = Teuchos::rcp(new Teuchos::ParameterList("Belos"));
  belos->set("Solver Type", "Pseudo Block GMRES");
  auto& gmres = belos->sublist("Solver Types").sublist("Pseudo Block GMRES");
  gmres.set("Convergence Tolerance", 1e-10);
  gmres.set("Maximum Iterations", 1000);
  gmres.set("Num Blocks", 40);
  gmres.set("Maximum Restarts", 50);
  if (verbose) {
    gmres.set("Verbosity", 0x7f);
    gmres.set("Output Frequency", 1);
  } else {
    gmres.set("Verbosity", 0);
  }
  Teuchos::ParameterList ifpack;
  std::string type;
  if (ranks == 1) {
    // A node-ordered chain has a banded tangent: RILUK(0) is then an exact LU.
    type = "RILUK";
    ifpack.set("fact: iluk level-of-fill", 0);
  } else {
    type = "SCHWARZ";
    ifpack.set("schwarz: overlap level", 1);
    ifpack.set("inner preconditioner name", "RILUK");
    ifpack.sublist("inner preconditioner parameters").set("fact: iluk level-of-fill", 0);
  }
  auto factory = Teuchos::rcp(new Thyra::BelosLinearOpWithSolveFactory<double>);
  factory->setParameterList(belos);
  factory->setPreconditionerFactory(makeIfpack2Preconditioner(type, ifpack), "Ifpack2");
  return factory;
}

}  // namespace
}  // namespace solver_detail
}  // namespace pipelay

extern "C" void pipelay_make_optional_solver(const char* name, int ranks, bool verbose,
                                             pipelay::solver_detail::LowsFactory* factory) {
  const std::string solver = name;
  if (solver == "klu2")
    *factory = pipelay::solver_detail::klu2();
  else if (solver == "gmres")
    *factory = pipelay::solver_detail::gmres(ranks, verbose);
  else
    throw std::invalid_argument("pipelay optional solvers: no linear solver \"" + solver + "\"");
}
