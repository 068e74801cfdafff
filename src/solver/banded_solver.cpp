#include "solver/banded_solver.h"
#include "solver/cast_to.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include <Teuchos_LAPACK.hpp>
#include <Teuchos_ParameterListAcceptorDefaultBase.hpp>
#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <Thyra_DetachedMultiVectorView.hpp>
#include <Thyra_LinearOpWithSolveBase.hpp>
#include <Thyra_MultiVectorStdOps.hpp>
#include <Thyra_TpetraThyraWrappers.hpp>

namespace pipelay {
namespace solver_detail {

namespace {

using Teuchos::RCP;
using Converter = Thyra::TpetraOperatorVectorExtraction<double, CrsMatrix::local_ordinal_type,
                                                        CrsMatrix::global_ordinal_type,
                                                        CrsMatrix::node_type>;
using RowPointers = CrsMatrix::local_matrix_host_type::row_map_type;
using ColumnIndices = CrsMatrix::local_matrix_host_type::index_type;

// Local point row of each local column index (one rank: every column is a row of this rank).
std::vector<int> columnToRow(const CrsMatrix& matrix) {
  const auto& rowMap = *matrix.getRowMap();
  const auto& colMap = *matrix.getColMap();
  const int nCols = static_cast<int>(colMap.getNodeNumElements());
  std::vector<int> rowOf(nCols);
  for (int c = 0; c < nCols; ++c) {
    const auto local = rowMap.getLocalElement(colMap.getGlobalElement(c));
    if (local == Teuchos::OrdinalTraits<int>::invalid())
      throw std::runtime_error("banded solver: column map has entries outside the row map "
                               "(the banded solver runs on one rank only)");
    rowOf[c] = local;
  }
  return rowOf;
}

const CrsMatrix& crsMatrixOf(const Thyra::LinearOpBase<double>& op) {
  RCP<const Thyra::LinearOpBase<double>> opRcp = Teuchos::rcpFromRef(op);
  auto tpetraOp = Converter::getConstTpetraOperator(opRcp);
  auto matrix = Teuchos::rcp_dynamic_cast<const CrsMatrix>(tpetraOp);
  if (matrix.is_null()) throw std::runtime_error("banded solver: operator is not a Tpetra::CrsMatrix");
  return *matrix;
}

// ---------------------------------------------------------------------------------------------
// Exact LU of a block-tridiagonal matrix with 6x6 blocks: block row i holds L_i (column i-1), D_i
// and U_i (column i+1), each possibly absent (zero). A = Lt Ut with
//   Lt: diagonal S_i, below it L_i;   Ut: identity diagonal, above it C_i = S_i^-1 U_i;
//   S_0 = D_0,  S_i = D_i - L_i C_{i-1}   (the Schur complements: block Gaussian elimination).
// Each S_i is factored (with its diagonal pivots in order, or partial pivoting where those would
// take a multiplier above 8: eliminate) after scaling its rows by the largest entry of the
// matrix row (S_i = R_i St_i; the scaling makes the pivot test below independent of units: the
// rows of prescribed DOF are identity rows next to stiffness rows of 1e10). There is no pivoting
// across blocks, so the accuracy depends on how the Schur complements grow: factor() refuses a
// pivot at round-off level of its row, and the caller checks the componentwise backward error of
// the first solution with each factorisation (refining it, else falling back to the band LU; see
// kMaxBackwardError for why the first).
//
// The blocks are read in place from the CSR values in the BlockGraph layout (nonlinear_problem.h):
// the 6 point rows of node i are consecutive and each has the same 6 n_i entries, n_i whole 6x6
// blocks with consecutive columns, in ascending order; block q of node i is then a row-major 6x6
// matrix at rowPtr[6i] + 6q with row stride 6 n_i, and each point row meets 6 n_i consecutive
// entries of x. No copy of the matrix is made.
//
// The arithmetic works on fixed-size Eigen matrices held in locals, so that the compiler knows
// nothing aliases them and keeps them in registers: the first version, plain loops writing
// through pointers into the factor storage, spent a third of its time on store-to-load
// dependencies and took almost twice as long.
class BlockTridiagonalLu {
 public:
  // Recognises the layout above with only i-1, i, i+1 coupled; false (and unusable) otherwise.
  bool setUp(const RowPointers& rowPtr, const ColumnIndices& colInd, const std::vector<int>& rowOf,
             int pointRows) {
    rows_.clear();
    factors_.clear();
    if (pointRows % 6 != 0) return false;
    const int nodes = pointRows / 6;
    std::vector<BlockRow> rows(nodes);
    for (int i = 0; i < nodes; ++i) {
      const long start = static_cast<long>(rowPtr(6 * i));
      const long length = static_cast<long>(rowPtr(6 * i + 1)) - start;
      if (length <= 0 || length % 6 != 0) return false;
      for (int a = 1; a <= 6; ++a)  // six equally long, consecutive point rows
        if (static_cast<long>(rowPtr(6 * i + a)) != start + a * length) return false;
      BlockRow& row = rows[i];
      row.stride = length;
      int previous = -1;
      for (long q = 0; q < length / 6; ++q) {
        const int firstColumn = rowOf[colInd(start + 6 * q)];
        if (firstColumn % 6 != 0) return false;
        const int which = firstColumn / 6 - i + 1;  // 0: node i-1, 1: node i, 2: node i+1
        if (which <= previous || which > 2) return false;
        previous = which;
        if (q == 0) row.firstColumn = firstColumn;
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b)
            if (rowOf[colInd(start + a * length + 6 * q + b)] != firstColumn + b) return false;
        row.offset[which] = start + 6 * q;
      }
      if (row.offset[1] < 0) return false;  // no diagonal block: S_i would be singular anyway
    }
    rows_.swap(rows);
    factors_.resize(nodes);
    return true;
  }
  bool usable() const { return !rows_.empty(); }

  // False when a diagonal block is numerically singular (or the matrix not finite): block LU
  // without pivoting across blocks does not apply, use a pivoting LU.
  bool factor(const double* values) {
    const int nodes = static_cast<int>(rows_.size());
    for (int i = 0; i < nodes; ++i) {
      const BlockRow& row = rows_[i];
      NodeFactor& f = factors_[i];
      const bool hasL = row.offset[0] >= 0;
      f.hasC = row.offset[2] >= 0;
      // R_i: the largest entry of each point row of A (its L_i, D_i, U_i, side by side in the CSR
      // values). A zero row (or NaN) makes A singular: let the band LU report it.
      Vector6d scale;
      forRowLength(row.stride, [&](auto n) {
        scale = rowMaxima<decltype(n)::value>(rowValues(values, row), row.stride);
      });
      if (!((scale.array() > 0).all() && (scale.array() < kInfinity).all())) return false;
      // [S_i | U_i | I] with S_i = D_i - L_i C_{i-1} (no U_i: zeros, carried along for nothing).
      // D_i and U_i are neighbours in the CSR rows.
      Augmented a;
      if (f.hasC) {
        a.leftCols<12>() = CouplingBlock(values + row.offset[1], Eigen::OuterStride<>(row.stride));
      } else {
        a.leftCols<6>() = block(values, row, 1);
        a.middleCols<6>(6).setZero();
      }
      a.rightCols<6>().setIdentity();
      if (hasL && factors_[i - 1].hasC)
        a.leftCols<6>().noalias() -= block(values, row, 0) * factors_[i - 1].c;
      // R_i^-1 [S_i | U_i | I] = [St_i | R_i^-1 U_i | R_i^-1]. Eliminating it factors
      // St_i = P^T L U and leaves L^-1 P applied to the rest; the back substitution with U then
      // makes that C_i = S_i^-1 U_i = St_i^-1 R_i^-1 U_i and S_i^-1 = St_i^-1 R_i^-1, twelve
      // right-hand sides at once. The solves multiply by S_i^-1: one matrix-vector product
      // instead of two triangular solves, whose chains of dependent steps made the solves slow
      // (0.76 against 1.25 us for 21 nodes). Both are accurate to cond(S_i) times round-off, and
      // the solutions' componentwise backward error is checked either way (solveColumn).
      a = scale.cwiseInverse().asDiagonal() * a;
      BlockLu lu;
      if (!eliminate(a, lu)) return false;
      Eigen::Block<Augmented, 6, 12> right = a.rightCols<12>();
      backSubstitute(lu, right);
      if (f.hasC) f.c = a.middleCols<6>(6);
      f.inverse = a.rightCols<6>();
    }
    return true;
  }

  // x <- A^-1 x, one column of 6 * nodes values.
  void solve(const double* values, double* x) const {
    const int nodes = static_cast<int>(rows_.size());
    // Lt y = b:  y_i = S_i^-1 (b_i - L_i y_{i-1}).
    for (int i = 0; i < nodes; ++i) {
      Vector6d v = segment(x, i);
      if (rows_[i].offset[0] >= 0) v.noalias() -= block(values, rows_[i], 0) * segment(x, i - 1);
      segment(x, i).noalias() = factors_[i].inverse * v;
    }
    // Ut x = y:  x_i = y_i - C_i x_{i+1}.
    for (int i = nodes - 2; i >= 0; --i)
      if (factors_[i].hasC) segment(x, i).noalias() -= factors_[i].c * segment(x, i + 1);
  }
  // x <- A^-T x.
  void solveTransposed(const double* values, double* x) const {
    const int nodes = static_cast<int>(rows_.size());
    // A^T = Ut^T Lt^T.  Ut^T z = b:  z_i = b_i - C_{i-1}^T z_{i-1}.
    for (int i = 1; i < nodes; ++i)
      if (factors_[i - 1].hasC)
        segment(x, i).noalias() -= factors_[i - 1].c.transpose() * segment(x, i - 1);
    // Lt^T x = z:  x_i = S_i^-T (z_i - L_{i+1}^T x_{i+1}).
    for (int i = nodes - 1; i >= 0; --i) {
      Vector6d v = segment(x, i);
      if (i + 1 < nodes && rows_[i + 1].offset[0] >= 0)
        v.noalias() -= block(values, rows_[i + 1], 0).transpose() * segment(x, i + 1);
      segment(x, i).noalias() = factors_[i].inverse.transpose() * v;
    }
  }

  // r = b - A x (transposed: b - A^T x) and the componentwise (Oettli-Prager) backward error
  //   omega = max_k |r_k| / (|A| |x| + |b|)_k,
  // the smallest relative change of the entries of A and b that makes x exact. Componentwise
  // rather than normwise: the rows differ by 10 orders of magnitude (prescribed DOF against
  // stiffness) and so may the solution's components; a normwise check accepted a block-LU solution
  // with a relative error of 1e-4 in its small components that the band LU got right. Infinite
  // when x is not finite.
  double residual(const double* values, const double* b, const double* x, bool transposed,
                  double* r) const {
    const int nodes = static_cast<int>(rows_.size());
    double worst = 0;
    for (int i = 0; i < nodes; ++i) {
      Vector6d ri = Eigen::Map<const Vector6d>(b + 6 * i);
      Vector6d bound = ri.cwiseAbs();
      if (transposed) {
        // Block column i of A times the blocks of x it meets: (A^T x)_i = sum_j A(j,i)^T x_j.
        for (int j = std::max(i - 1, 0); j <= std::min(i + 1, nodes - 1); ++j) {
          const BlockRow& row = rows_[j];
          const int q = i - j + 1;
          if (row.offset[q] < 0) continue;
          const auto A = block(values, row, q).transpose();
          const Eigen::Map<const Vector6d> xj(x + 6 * j);
          ri.noalias() -= A * xj;
          bound.noalias() += A.cwiseAbs() * xj.cwiseAbs();
        }
      } else {
        // Each point row of block row i against the consecutive entries of x it meets, in one
        // pass: 6-column blocks cut the rows into vectors of 6, which AVX handles as 4 + 2.
        const BlockRow& row = rows_[i];
        forRowLength(row.stride, [&](auto n) {
          rowProducts<decltype(n)::value>(rowValues(values, row), row.stride, x + row.firstColumn,
                                          ri, bound);
        });
      }
      Eigen::Map<Vector6d>(r + 6 * i) = ri;
      const auto e = ri.cwiseAbs().array();
      // e == 0 also where the bound is 0 (then every term is): no error there. NaN fails e < inf.
      if (!((e == 0) || (e < kInfinity && bound.array() < kInfinity)).all()) return kInfinity;
      worst = std::max(worst, (e == 0).select(0.0, e / bound.array()).maxCoeff());
    }
    return worst;
  }

 private:
  using Matrix6d = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  // [S_i | U_i | I] side by side: a row of 18 is two AVX-512 packets and a quarter (a row of 6
  // needs a packet for six values).
  using Augmented = Eigen::Matrix<double, 6, 18, Eigen::RowMajor>;
  using CouplingBlock = Eigen::Map<const Eigen::Matrix<double, 6, 12, Eigen::RowMajor>,
                                   Eigen::Unaligned, Eigen::OuterStride<>>;
  using ConstBlock = Eigen::Map<const Matrix6d, Eigen::Unaligned, Eigen::OuterStride<>>;
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // A pivot at this multiple of round-off, relative to the largest entry of its row of A, is
  // cancellation noise: every digit of it was lost in forming the Schur complement.
  static constexpr double kTinyPivot = 64 * std::numeric_limits<double>::epsilon();
  // The largest multiplier eliminateInOrder accepts: threshold pivoting's 1/u with u = 1/8, a
  // common choice between stability and keeping the diagonal pivots. Larger ones pivot.
  static constexpr double kMaxMultiplier = 8;

  struct BlockRow {
    long offset[3] = {-1, -1, -1};  // first CSR value of L_i, D_i, U_i; -1 when absent
    long stride = 0;                // CSR values per point row: 6 * (blocks in the row)
    int firstColumn = 0;            // point column of the row's first block
  };
  // Everything the solves need of node i, together in memory.
  struct NodeFactor {
    Matrix6d inverse;  // S_i^-1
    Matrix6d c;        // C_i = S_i^-1 U_i (when U_i exists)
    bool hasC = false;
  };
  // The LU factors of one scaled diagonal block St_i, while it is eliminated.
  struct BlockLu {
    Matrix6d u;             // P St_i = L U: U on and above the diagonal (L is applied, not kept)
    Vector6d inversePivot;  // 1 / U(k,k)
  };

  static ConstBlock block(const double* values, const BlockRow& row, int which) {
    return ConstBlock(values + row.offset[which], Eigen::OuterStride<>(row.stride));
  }
  static Eigen::Map<Vector6d> segment(double* x, int i) { return Eigen::Map<Vector6d>(x + 6 * i); }
  // The first CSR value of block row i (the blocks are in ascending column order).
  static const double* rowValues(const double* values, const BlockRow& row) {
    return values + (row.offset[0] >= 0 ? row.offset[0] : row.offset[1]);
  }
  // f(std::integral_constant<int, N>()) for the point-row length N = row.stride (6, 12 or 18), so
  // that the row loops below have fixed sizes.
  template <class F>
  static void forRowLength(long stride, F&& f) {
    if (stride == 18)
      f(std::integral_constant<int, 18>());
    else if (stride == 12)
      f(std::integral_constant<int, 12>());
    else
      f(std::integral_constant<int, 6>());
  }

  // Gaussian elimination of the left block of a (its U and pivots into lu), every row operation
  // applied to the right columns as well, which so become L^-1 P times themselves; false at a
  // tiny pivot. Each elimination updates whole rows (fixed-size packet operations, no loop over a
  // shrinking column range: that scalar loop was a third of factor()). The columns left of the
  // pivot then collect round-off residue instead of zeros; they are never read. Columns from the
  // pivot on get exactly the arithmetic of the textbook loop.
  //
  // First with the diagonal pivots in order, without searching for the largest (the diagonal
  // blocks of a tangent scaled by rows are nearly symmetric and positive definite, where
  // elimination needs no exchanges; the search, the exchanges and their branches were an eighth
  // of factor()); then, where that meets a tiny pivot or a multiplier above kMaxMultiplier (which
  // bounds the growth of the rows as threshold pivoting does), again with partial pivoting.
  static bool eliminate(Augmented& a, BlockLu& lu) {
    const Augmented original = a;
    if (eliminateInOrder(a, lu)) return true;
    a = original;
    return eliminatePivoting(a, lu);
  }
  static bool eliminateInOrder(Augmented& a, BlockLu& lu) {
    bool large = false;
    for (int k = 0; k < 6; ++k) {
      const double pivot = a(k, k);
      if (!(std::abs(pivot) > kTinyPivot && std::abs(pivot) < kInfinity)) return false;
      const double inversePivot = 1.0 / pivot;
      lu.inversePivot[k] = inversePivot;
      for (int r = k + 1; r < 6; ++r) {
        const double m = a(r, k) * inversePivot;
        large |= !(std::abs(m) <= kMaxMultiplier);
        a.row(r) -= m * a.row(k);
      }
    }
    if (large) return false;
    lu.u.triangularView<Eigen::Upper>() = a.leftCols<6>();
    return true;
  }
  static bool eliminatePivoting(Augmented& a, BlockLu& lu) {
    for (int k = 0; k < 6; ++k) {
      int p = k;
      double largest = std::abs(a(k, k));
      for (int r = k + 1; r < 6; ++r)
        if (std::abs(a(r, k)) > largest) {
          largest = std::abs(a(r, k));
          p = r;
        }
      if (p != k) a.row(k).swap(a.row(p));
      const double pivot = a(k, k);
      if (!(std::abs(pivot) > kTinyPivot && std::abs(pivot) < kInfinity)) return false;
      const double inversePivot = 1.0 / pivot;
      lu.inversePivot[k] = inversePivot;
      for (int r = k + 1; r < 6; ++r) a.row(r) -= (a(r, k) * inversePivot) * a.row(k);
    }
    lu.u.triangularView<Eigen::Upper>() = a.leftCols<6>();
    return true;
  }
  // X <- U^-1 X for the 6 x N right-hand sides X.
  template <class Rhs>
  static void backSubstitute(const BlockLu& lu, Rhs& x) {
    for (int r = 5; r >= 0; --r) {
      for (int k = r + 1; k < 6; ++k) x.row(r) -= lu.u(r, k) * x.row(k);
      x.row(r) *= lu.inversePivot[r];
    }
  }
  // The largest magnitude in each of the 6 point rows at v (N values each, row stride `stride`).
  template <int N>
  static Vector6d rowMaxima(const double* v, long stride) {
    constexpr int kWhole = N / 4 * 4, kRest = N - kWhole;
    using Head = Eigen::Matrix<double, 1, kWhole>;
    using Rest = Eigen::Matrix<double, 1, kRest == 0 ? 1 : kRest>;  // unused when kRest == 0
    Vector6d maxima;
    for (int a = 0; a < 6; ++a) {
      maxima[a] = Eigen::Map<const Head>(v + a * stride).cwiseAbs().maxCoeff();
      if constexpr (kRest != 0)
        maxima[a] = std::max(maxima[a],
                             Eigen::Map<const Rest>(v + a * stride + kWhole).cwiseAbs().maxCoeff());
    }
    return maxima;
  }
  // ri -= (the 6 point rows at v, N values each, row stride `stride`) x and bound += |rows| |x|,
  // for the N consecutive values of x at xs. Cut into 4k + rest: whole AVX packets but for one.
  template <int N>
  static void rowProducts(const double* v, long stride, const double* xs, Vector6d& ri,
                          Vector6d& bound) {
    constexpr int kWhole = N / 4 * 4, kRest = N - kWhole;
    using Head = Eigen::Matrix<double, 1, kWhole>;
    using Rest = Eigen::Matrix<double, 1, kRest == 0 ? 1 : kRest>;  // unused when kRest == 0
    const Eigen::Map<const Head> xHead(xs);
    const Head xHeadAbs = xHead.cwiseAbs();
    for (int a = 0; a < 6; ++a) {
      const Eigen::Map<const Head> head(v + a * stride);
      double product = head.dot(xHead), magnitude = head.cwiseAbs().dot(xHeadAbs);
      if constexpr (kRest != 0) {
        const Eigen::Map<const Rest> rest(v + a * stride + kWhole), xRest(xs + kWhole);
        product += rest.dot(xRest);
        magnitude += rest.cwiseAbs().dot(xRest.cwiseAbs());
      }
      ri[a] -= product;
      bound[a] += magnitude;
    }
  }
  std::vector<BlockRow> rows_;
  std::vector<NodeFactor> factors_;
};

// ---------------------------------------------------------------------------------------------
class BandedLows : public Thyra::LinearOpWithSolveBase<double> {
 public:
  explicit BandedLows(bool allowBlockLu) : allowBlockLu_(allowBlockLu) {}

  RCP<const Thyra::VectorSpaceBase<double>> range() const override {
    return fwdOp_.is_null() ? Teuchos::null : fwdOp_->range();
  }
  RCP<const Thyra::VectorSpaceBase<double>> domain() const override {
    return fwdOp_.is_null() ? Teuchos::null : fwdOp_->domain();
  }
  std::string description() const override {
    return std::string("pipelay::BandedLows (") +
           (useBlockLu_ ? "block-tridiagonal LU" : "LAPACK band LU") + ")";
  }

  // Factors the operator's matrix. The operator must not change until the next initialize (the
  // Thyra contract): the block LU reads its off-diagonal blocks from the matrix when solving.
  void initialize(const RCP<const Thyra::LinearOpSourceBase<double>>& source) {
    RCP<const Thyra::LinearOpBase<double>> op = source->getOp();
    const CrsMatrix& matrix = matrixOf(*op);
    if (&matrix != matrix_ || matrix.getCrsGraph().get() != graph_) {
      if (matrix.getComm()->getSize() != 1)
        throw std::runtime_error("banded solver: needs the whole matrix on one MPI rank");
      setUpStructure(matrix);
    }
    source_ = source;
    fwdOp_ = op;
    // The values array stays put until the next initialize (the contract above): look it up once.
    values_ = matrix.getLocalMatrixHost().values.data();
    useBlockLu_ = blockLu_.usable() && blockLu_.factor(values_);
    factorsChecked_ = false;
    if (!useBlockLu_) factorBand();
  }

  void uninitialize(RCP<const Thyra::LinearOpSourceBase<double>>* source) {
    if (source) *source = source_;
    source_ = Teuchos::null;
    fwdOp_ = Teuchos::null;
  }
  RCP<const Thyra::LinearOpSourceBase<double>> source() const { return source_; }

 protected:
  bool opSupportedImpl(Thyra::EOpTransp t) const override {
    return !fwdOp_.is_null() && Thyra::opSupported(*fwdOp_, t);
  }
  void applyImpl(Thyra::EOpTransp t, const Thyra::MultiVectorBase<double>& X,
                 const Teuchos::Ptr<Thyra::MultiVectorBase<double>>& Y, double alpha,
                 double beta) const override {
    Thyra::apply(*fwdOp_, t, X, Y, alpha, beta);
  }
  bool solveSupportsImpl(Thyra::EOpTransp t) const override {
    return t == Thyra::NOTRANS || t == Thyra::TRANS || t == Thyra::CONJTRANS;
  }
  bool solveSupportsSolveMeasureTypeImpl(Thyra::EOpTransp t,
                                         const Thyra::SolveMeasureType&) const override {
    return solveSupportsImpl(t);  // a direct solve meets any tolerance
  }
  Thyra::SolveStatus<double> solveImpl(Thyra::EOpTransp t, const Thyra::MultiVectorBase<double>& B,
                                       const Teuchos::Ptr<Thyra::MultiVectorBase<double>>& X,
                                       const Teuchos::Ptr<const Thyra::SolveCriteria<double>>)
      const override {
    const bool transposed = t != Thyra::NOTRANS;
    if (useBlockLu_ && !solveBlock(transposed, B, X)) {
      // The block LU's answer is not what a backward-stable solve gives: this matrix needs
      // pivoting across blocks. Factor it again with the band LU (which then serves until the next
      // factorisation) and solve from scratch.
      useBlockLu_ = false;
      factorBand();
    }
    if (!useBlockLu_) {
      Thyra::assign(X, B);
      solveBand(transposed, X);
    }
    Thyra::SolveStatus<double> status;
    status.solveStatus = Thyra::SOLVE_STATUS_CONVERGED;
    status.achievedTol = 0.0;
    return status;
  }

 private:
  // Largest acceptable componentwise backward error (BlockTridiagonalLu::residual) of a block-LU
  // solution: x is then the exact solution for entries of A and b changed by at most this much
  // relative to themselves. The hanging-riser Jacobians of element_benchmark give 3e-16 to 2e-15
  // (20 to 10^5 elements); block growth (no pivoting across blocks) on wild, diverging iterates
  // gave 1e-10 to 1e-4 before refinement.
  // The first solve after each factorisation is checked; once one has passed without refinement,
  // later solves with the same factors (modified Newton's reused tangent, 1.4 per J-lay time step)
  // are not, as their backward error is bounded by the same factors' growth, |L||U| against |A|,
  // which that solve has shown to be small. A later solve that were still inaccurate could not
  // make Newton accept a wrong state: convergence also needs the residual, evaluated exactly, within
  // its tolerance; it would only cost iterations. (Checking each solve was 1.6 % of the step.)
  static constexpr double kMaxBackwardError = 1e-12;
  // Steps of iterative refinement with the block factors before falling back to the band LU. One
  // step in the working precision recovers the accuracy that moderate growth lost (Skeel 1980);
  // it costs a residual and a solve, and happens only when the check fails.
  static constexpr int kMaxRefinements = 2;

  // crsMatrixOf(op), without its casts (~1.2k instructions) while op is a Thyra::TpetraLinearOp
  // that wraps the Tpetra operator of the previous call: held in operator_, that operator cannot
  // have been replaced by another object at the same address.
  const CrsMatrix& matrixOf(const Thyra::LinearOpBase<double>& op) {
    using ThyraTpetraOp = Thyra::TpetraLinearOp<double, CrsMatrix::local_ordinal_type,
                                                CrsMatrix::global_ordinal_type, CrsMatrix::node_type>;
    const auto* wrapper = castTo<const ThyraTpetraOp>(&op);
    if (wrapper == nullptr) {
      operator_ = Teuchos::null;
      return crsMatrixOf(op);
    }
    RCP<const Tpetra::Operator<double, CrsMatrix::local_ordinal_type, CrsMatrix::global_ordinal_type,
                               CrsMatrix::node_type>>
        tpetraOp = wrapper->getConstTpetraOperator();
    if (tpetraOp.get() != operator_.get()) {
      operatorMatrix_ = &crsMatrixOf(op);
      operator_ = tpetraOp;
    }
    return *operatorMatrix_;
  }

  void setUpStructure(const CrsMatrix& matrix) {
    const auto local = matrix.getLocalMatrixHost();
    rowOf_ = columnToRow(matrix);
    n_ = static_cast<int>(matrix.getNodeNumRows());
    matrix_ = &matrix;
    graph_ = matrix.getCrsGraph().get();
    ab_.clear();  // the band LU is set up on first use only
    if (!allowBlockLu_ || !blockLu_.setUp(local.graph.row_map, local.graph.entries, rowOf_, n_))
      blockLu_ = BlockTridiagonalLu();
    else
      residual_.assign(n_, 0.0);
  }

  // X <- A^-1 B, each column checked (and refined if need be); false when a column stays above
  // kMaxBackwardError. Tpetra vectors (what NOX solves with) are read and written in place: Thyra's
  // assign and detached views cost more than the block solve itself.
  bool solveBlock(bool transposed, const Thyra::MultiVectorBase<double>& B,
                  const Teuchos::Ptr<Thyra::MultiVectorBase<double>>& X) const {
    using ThyraTpetraVector = Thyra::TpetraVector<double, CrsMatrix::local_ordinal_type,
                                                  CrsMatrix::global_ordinal_type,
                                                  CrsMatrix::node_type>;
    const auto* bVector = castTo<const ThyraTpetraVector>(&B);
    auto* xVector = castTo<ThyraTpetraVector>(X.get());
    if (bVector != nullptr && xVector != nullptr) {
      const auto b = bVector->getConstTpetraVector()->getLocalViewHost(Tpetra::Access::ReadOnly);
      const auto x = xVector->getTpetraVector()->getLocalViewHost(Tpetra::Access::ReadWrite);
      if (static_cast<int>(x.extent(0)) != n_ || static_cast<int>(b.extent(0)) != n_)
        throw std::runtime_error("banded solver: vector size mismatch");
      return solveColumn(transposed, b.data(), x.data());
    }
    Thyra::ConstDetachedMultiVectorView<double> b(B);
    Thyra::DetachedMultiVectorView<double> x(*X);
    if (x.subDim() != n_ || b.subDim() != n_)
      throw std::runtime_error("banded solver: vector size mismatch");
    for (Teuchos::Ordinal j = 0; j < x.numSubCols(); ++j)
      if (!solveColumn(transposed, b.values() + j * b.leadingDim(), x.values() + j * x.leadingDim()))
        return false;
    return true;
  }
  bool solveColumn(bool transposed, const double* b, double* x) const {
    const auto solve = [&](double* y) {
      transposed ? blockLu_.solveTransposed(values_, y) : blockLu_.solve(values_, y);
    };
    if (x != b) std::copy(b, b + n_, x);
    solve(x);
    if (factorsChecked_) return true;
    double* r = residual_.data();
    for (int step = 0;; ++step) {
      const double omega = blockLu_.residual(values_, b, x, transposed, r);
      if (omega <= kMaxBackwardError) {
        factorsChecked_ = step == 0;  // factors that needed refinement need it every time
        return true;
      }
      if (step == kMaxRefinements || !(omega < 1)) return false;  // omega >= 1: no solution
      solve(r);  // x <- x + A^-1 (b - A x)
      for (int k = 0; k < n_; ++k) x[k] += r[k];
    }
  }

  // The band LU's half-bandwidths and storage, on first use only (for a chain it is never needed).
  void setUpBand() const {
    const auto local = matrix_->getLocalMatrixHost();
    const auto& rowPtr = local.graph.row_map;
    const auto& colInd = local.graph.entries;
    kl_ = ku_ = 0;
    for (int i = 0; i < n_; ++i)
      for (auto e = rowPtr(i); e < rowPtr(i + 1); ++e) {
        const int j = rowOf_[colInd(e)];
        kl_ = std::max(kl_, i - j);
        ku_ = std::max(ku_, j - i);
      }
    ldab_ = 2 * kl_ + ku_ + 1;
    ab_.assign(static_cast<size_t>(ldab_) * n_, 0.0);
    pivots_.assign(n_, 0);
  }

  void factorBand() const {
    if (ab_.empty()) setUpBand();
    // dgbtrf reads rows kl..ldab-1 of each column (the first kl rows are its fill-in workspace):
    // clear those, as a previous factorisation left its factors in the band positions that lie
    // outside the sparsity pattern.
    for (long j = 0; j < n_; ++j)
      std::fill(ab_.begin() + j * ldab_ + kl_, ab_.begin() + (j + 1) * ldab_, 0.0);
    // A(i,j) lives at AB(kl+ku+i-j, j), column-major with leading dimension ldab. Positions are
    // computed on the fly: a stored index per entry would be 8 bytes per entry more to read (and
    // 170 MB more to hold at 10^5 elements).
    const auto local = matrix_->getLocalMatrixHost();
    const auto& rowPtr = local.graph.row_map;
    const auto& colInd = local.graph.entries;
    const double* v = local.values.data();
    double* ab = ab_.data();
    for (long i = 0; i < n_; ++i)
      for (auto e = rowPtr(i); e < rowPtr(i + 1); ++e) {
        const long j = rowOf_[colInd(e)];
        ab[kl_ + ku_ + i - j + j * ldab_] = v[e];
      }
    int info = 0;
    lapack_.GBTRF(n_, n_, kl_, ku_, ab_.data(), ldab_, pivots_.data(), &info);
    if (info != 0) {
      std::ostringstream msg;
      msg << "banded solver: singular Jacobian (dgbtrf info " << info << ")";
      throw std::runtime_error(msg.str());
    }
  }

  void solveBand(bool transposed, const Teuchos::Ptr<Thyra::MultiVectorBase<double>>& X) const {
    Thyra::DetachedMultiVectorView<double> view(*X);
    if (view.subDim() != n_) throw std::runtime_error("banded solver: vector size mismatch");
    int info = 0;
    lapack_.GBTRS(transposed ? 'T' : 'N', n_, kl_, ku_, static_cast<int>(view.numSubCols()),
                  ab_.data(), ldab_, pivots_.data(), view.values(),
                  static_cast<int>(view.leadingDim()), &info);
    if (info != 0) throw std::runtime_error("banded solver: dgbtrs failed");
  }

  const bool allowBlockLu_;
  RCP<const Thyra::LinearOpSourceBase<double>> source_;
  RCP<const Thyra::LinearOpBase<double>> fwdOp_;
  const CrsMatrix* matrix_ = nullptr;
  // matrixOf's last answer and the Tpetra operator it was found for.
  RCP<const Tpetra::Operator<double, CrsMatrix::local_ordinal_type, CrsMatrix::global_ordinal_type,
                             CrsMatrix::node_type>>
      operator_;
  const CrsMatrix* operatorMatrix_ = nullptr;
  const void* graph_ = nullptr;
  const double* values_ = nullptr;  // the matrix's CSR values, as of initialize
  std::vector<int> rowOf_;
  int n_ = 0;
  BlockTridiagonalLu blockLu_;
  mutable std::vector<double> residual_;  // scratch of the block-LU solution check
  // Whether a solution with the current block factors has passed that check unrefined: then the
  // later solves with them are not checked (see kMaxBackwardError).
  mutable bool factorsChecked_ = false;
  // Which factorisation holds the current matrix. Mutable: a solve may switch to the band LU.
  mutable bool useBlockLu_ = false;
  // Band LU, set up lazily (for a chain it is never needed).
  mutable int kl_ = 0, ku_ = 0, ldab_ = 1;
  mutable std::vector<double> ab_;
  mutable std::vector<int> pivots_;
  Teuchos::LAPACK<int, double> lapack_;
};

class BandedLowsFactory : public Thyra::LinearOpWithSolveFactoryBase<double>,
                          public Teuchos::ParameterListAcceptorDefaultBase {
 public:
  bool isCompatible(const Thyra::LinearOpSourceBase<double>& source) const override {
    try {
      const CrsMatrix& matrix = crsMatrixOf(*source.getOp());
      return matrix.getComm()->getSize() == 1;
    } catch (const std::exception&) {
      return false;
    }
  }
  RCP<Thyra::LinearOpWithSolveBase<double>> createOp() const override {
    return Teuchos::rcp(new BandedLows(allowBlockLu_));
  }
  void initializeOp(const RCP<const Thyra::LinearOpSourceBase<double>>& source,
                    Thyra::LinearOpWithSolveBase<double>* op,
                    const Thyra::ESupportSolveUse) const override {
    Teuchos::dyn_cast<BandedLows>(*op).initialize(source);
  }
  void uninitializeOp(Thyra::LinearOpWithSolveBase<double>* op,
                      RCP<const Thyra::LinearOpSourceBase<double>>* source,
                      RCP<const Thyra::PreconditionerBase<double>>* prec,
                      RCP<const Thyra::LinearOpSourceBase<double>>* approxSource,
                      Thyra::ESupportSolveUse* use) const override {
    Teuchos::dyn_cast<BandedLows>(*op).uninitialize(source);
    if (prec) *prec = Teuchos::null;
    if (approxSource) *approxSource = Teuchos::null;
    if (use) *use = Thyra::SUPPORT_SOLVE_UNSPECIFIED;
  }
  // Preconditioner input is meaningless for a direct solve: ignore it.
  bool supportsPreconditionerInputType(const Thyra::EPreconditionerInputType) const override {
    return false;
  }

  void setParameterList(const RCP<Teuchos::ParameterList>& list) override {
    list->validateParametersAndSetDefaults(*getValidParameters());
    allowBlockLu_ = list->get<std::string>("Method") == "auto";
    setMyParamList(list);
  }
  RCP<const Teuchos::ParameterList> getValidParameters() const override {
    static RCP<const Teuchos::ParameterList> valid = [] {
      auto list = Teuchos::rcp(new Teuchos::ParameterList("Banded"));
      list->set("Method", "auto",
                "\"auto\": block-tridiagonal LU for a chain of 6x6 node blocks, else (and as its "
                "fallback) LAPACK band LU; \"band\": LAPACK band LU always",
                Teuchos::rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("auto", "band"))));
      return list;
    }();
    return valid;
  }
  std::string description() const override {
    return "pipelay::BandedLowsFactory (block-tridiagonal LU, LAPACK dgbtrf)";
  }

 private:
  bool allowBlockLu_ = true;
};

}  // namespace

Bandwidth computeBandwidth(const CrsMatrix& matrix) {
  const auto local = matrix.getLocalMatrixHost();
  const std::vector<int> rowOf = columnToRow(matrix);
  Bandwidth b;
  const int n = static_cast<int>(matrix.getNodeNumRows());
  for (int i = 0; i < n; ++i)
    for (auto e = local.graph.row_map(i); e < local.graph.row_map(i + 1); ++e) {
      const int j = rowOf[local.graph.entries(e)];
      b.lower = std::max(b.lower, i - j);
      b.upper = std::max(b.upper, j - i);
    }
  return b;
}

RCP<Thyra::LinearOpWithSolveFactoryBase<double>> makeBandedLowsFactory() {
  return Teuchos::rcp(new BandedLowsFactory);
}

}  // namespace solver_detail
}  // namespace pipelay
