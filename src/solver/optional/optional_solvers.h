// The linear solvers pipelay loads only when a scene asks for them (plugins/plugin_library.h):
// Amesos2's KLU2 and Belos' GMRES with our Ifpack2 preconditioner, as Thyra linear-op-with-solve
// factories. Built as the plugin libpipelay_optional_solvers.so; nox_solver.cpp looks up this one
// function in it.
#pragma once

#include <Teuchos_RCP.hpp>
#include <Thyra_LinearOpWithSolveFactoryBase.hpp>

namespace pipelay {
namespace solver_detail {

using LowsFactory = Teuchos::RCP<const Thyra::LinearOpWithSolveFactoryBase<double>>;

constexpr const char* kOptionalSolversPlugin = "libpipelay_optional_solvers.so";
constexpr const char* kMakeOptionalSolver = "pipelay_make_optional_solver";

}  // namespace solver_detail
}  // namespace pipelay

// The plugin's entry point: sets *factory to the factory of linear solver `name` ("klu2" or
// "gmres") for a problem on `ranks` MPI ranks; `verbose`: GMRES reports its iterations.
extern "C" void pipelay_make_optional_solver(const char* name, int ranks, bool verbose,
                                             pipelay::solver_detail::LowsFactory* factory);
