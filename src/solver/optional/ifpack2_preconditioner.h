// Internal to the solver layer (includes Trilinos): an Ifpack2 preconditioner factory for Thyra
// (Belos' linear-op-with-solve factory takes it) that keeps the Ifpack2 object across Newton
// iterations and only recomputes it numerically (Thyra's stock Ifpack2 adapter creates and
// initialises a new one on every Jacobian, the dominant cost of the GMRES route, and its parameter
// validation rejects Schwarz's inner preconditioner settings). Configured in C++.
#pragma once

#include <string>

#include <Teuchos_ParameterList.hpp>
#include <Teuchos_RCP.hpp>
#include <Thyra_PreconditionerFactoryBase.hpp>

namespace pipelay {
namespace solver_detail {

// type: Ifpack2::Factory name ("RILUK", "SCHWARZ", ...); settings: its parameter list.
Teuchos::RCP<Thyra::PreconditionerFactoryBase<double>> makeIfpack2Preconditioner(
    const std::string& type, const Teuchos::ParameterList& settings);

}  // namespace solver_detail
}  // namespace pipelay
