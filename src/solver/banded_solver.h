// Internal to the solver layer (includes Trilinos): a direct solver for Tpetra CRS matrices on one
// rank, wrapped as a Thyra linear-op-with-solve factory, like Thyra's adapters of the Amesos2 direct
// solvers.
//
// Two exact factorisations behind one name:
//  - block-tridiagonal LU (6x6 blocks) when the matrix has the BlockGraph point layout and node i
//    couples only to nodes i-1, i, i+1 (a single line ordered node by node): no pivoting across
//    blocks; inside each diagonal block the diagonal pivots in order, or partial pivoting where
//    a multiplier would exceed 8 (threshold pivoting). Read in place from the CSR values, with
//    far fewer flops and far less memory than the band LU, whose band (2 kl + ku + 1 = 34 rows per
//    point column) is mostly fill-in workspace;
//  - LAPACK band LU (dgbtrf/dgbtrs, partial pivoting over the whole band) for any other banded
//    sparsity, and as the fallback of the block LU: when a diagonal-block pivot is at round-off
//    level, or when a block-LU solution's componentwise backward error stays above 1e-12 after up
//    to two steps of iterative refinement (every solution is checked), the band LU factors the
//    same matrix and solves again. Block LU without inter-block pivoting is not backward stable
//    for every matrix; the check makes sure it is for the one at hand.
// Parameter (the factory's parameter list): "Method" = "auto"
// (the above, default) or "band" (band LU only, for comparisons).
//
// Why a LinearOpWithSolveFactory and not a Belos preconditioner: both factorisations are exact, so
// the Belos route would only add a Krylov iteration (an extra residual apply, orthogonalisation and
// the Belos setup per solve) for nothing; as a LOWS factory a Newton step costs one factorisation
// and one solve.
#pragma once

#include <Teuchos_RCP.hpp>
#include <Thyra_LinearOpWithSolveFactoryBase.hpp>

#include <Tpetra_CrsMatrix.hpp>

namespace pipelay {
namespace solver_detail {

using CrsMatrix = Tpetra::CrsMatrix<double>;

// Half-bandwidths (point rows/columns) of a matrix's sparsity on one rank, in row-map order.
struct Bandwidth {
  int lower = 0;  // kl: max(row - column)
  int upper = 0;  // ku: max(column - row)
};
Bandwidth computeBandwidth(const CrsMatrix& matrix);

Teuchos::RCP<Thyra::LinearOpWithSolveFactoryBase<double>> makeBandedLowsFactory();

}  // namespace solver_detail
}  // namespace pipelay
