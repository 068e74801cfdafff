// The corotational element of formulation.md §1 with its internal force and exact consistent
// tangent by the analytic chain rule.
//
// The function computed is the one of the automatic-differentiation oracle
// (corotational_element_reference.cpp), to round-off: the same element frame (chord and the
// normalised quaternion sum as mean rotation, Crisfield's e2, e3), the same local DOF (arcsines of
// (3)), the same strain energy 1/2 d_l^T K_l d_l. Only the way its first and second derivatives are
// obtained differs: the oracle carries a 9x9 Hessian through every one of a few hundred arithmetic
// operations; here the derivatives are assembled from a handful of closed-form pieces, about 50
// times faster (0.65 us against 32 us with the tangent; tools/benchmarks/element_benchmark.cpp).
//
// Variables. The energy depends on the nodes through nine numbers a = [c, alpha, beta]: the change
// c of the chord x2 - x1 and the spins alpha, beta of the two triads (T <- exp(~alpha) T,
// U <- exp(~beta) U). A rigid translation costs nothing. Every derivative below is taken at a = 0.
//
// Structure of the derivatives. The rotational local DOF are d_k = asin(s_k / 2), where each
// twice-sine s_k is a sum of two dot products e_i . t_j (node 1) or e_i . u_j (node 2). With
// f = K_l d_l the local forces,
//   gradient  g = S^T (d' f)
//   Hessian   H = S^T (D K_l D + diag(f d'')) S + sum_k (f_k d'_k) d2 s_k + f_axial d2 L
// where S stacks the gradients of the s_k and of L, d', d'' are the derivatives of asin(s/2) and
// D = diag(d'). The first term is a product of first derivatives only. The second term never needs
// the Hessian of an individual s_k: it is the Hessian of the single scalar
// Phi = sum_k lambda_k s_k, lambda = d' f frozen, which is sum_i e_i . p_i with p_i a fixed
// combination of the nodal axes (weightedAxes). Its gradient is the internal force; its Hessian
// follows the product rule
//   d2(e . p) = <e''; p> + e'^T p' + p'^T e' + <p''; e>
// in which <x''; y> = sum_c y_c d2 x_c (the "curvature of x weighted by y") is linear in the weight
// y. So the weights of all six dot products are collected per vector first, and each of the
// three curvatures (of e1, of R, of the nodal axes) is evaluated once, in closed form.
//
// Frame variables. The element frame is made of the chord direction e1 and the mean rotation
// R = [r1 r2 r3] (Crisfield's e_i = r_i - 1/2 kappa_i n for i = 2, 3, kappa_i = r_i . e1,
// n = e1 + r1), and to first order these change through two 3-vectors only: de1 = A dc with
// A = (I - e1 e1^T) / L, and the mean rotation's spin dgamma = G [dalpha; dbeta] with
// G = [(I + ~w)/2, (I - ~w)/2] (setMeanRotation). The nodal axes turn with dalpha and dbeta
// directly. So every first derivative is kept as the 3-vectors it takes dot products with in the
// twelve frame variables v = [de1, dgamma, dalpha, dbeta], every product of first derivatives and
// every part of Phi'' that is bilinear in them is collected in a 12x12 matrix over v
// (FrameHessian), and the chain rule through A and G is applied once, to the sums (chainRule).
// What is left are the second derivatives of e1 and gamma themselves (addChordTerms,
// addMeanRotationSecondOrder), added over a directly.
//
// Cost. At -O2 Eigen neither unrolls nor inlines a 3x3 matrix product; every product below has a
// factor ~w, A or a diagonal, or is a sum of outer products, and is written column by column
// (crossColumns, timesTransposed, ...) as cross products, dot products and axpys.
#include "beam/corotational_element.h"

#include <cmath>
#include <stdexcept>

#include "vector3.h"

namespace pipelay {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using Array6d = Eigen::Array<double, 6, 1>;

// m += ~v, the cross-product matrix (~v x = v x x), into any 3x3 matrix or block.
template <typename Block>
inline void addCrossMatrix(const Vector3d& v, Block&& m) {
  m(0, 1) -= v.z();
  m(0, 2) += v.y();
  m(1, 0) += v.z();
  m(1, 2) -= v.x();
  m(2, 0) -= v.y();
  m(2, 1) += v.x();
}

// X ~w: every row of X crossed with w.
inline Matrix3d crossRows(const Matrix3d& X, const Vector3d& w) {
  Matrix3d r;
  for (int i = 0; i < 3; ++i) r.row(i) = X.row(i).cross(w.transpose());
  return r;
}

// L R^T = sum_k L_k R_k^T over the columns of an m x n and a 3 x n matrix.
template <typename Left, typename Right>
inline Eigen::Matrix<double, Left::RowsAtCompileTime, 3> timesTransposed(const Left& L,
                                                                         const Right& R) {
  Eigen::Matrix<double, Left::RowsAtCompileTime, 3> r;
  for (int j = 0; j < 3; ++j) r.col(j).noalias() = L * R.row(j).transpose();
  return r;
}

// What an evaluation reads: the local state alone (evaluateCorotationalSection), or also what the
// nodal forces and the tangent take, the spin terms of the geometry and the derivatives of the
// local rotations.
enum class Use { section, forces };

// The element's configuration at a = 0. Arrays count from 0 where the formulas count from 1:
// E.col(0) is e1, R.col(1) is r2, kappa[2] is kappa_3.
struct Geometry {
  Matrix3d T, U;  // nodal triads [t1 t2 t3], [u1 u2 u3]
  Matrix3d R;     // mean rotation [r1 r2 r3]
  Vector3d w;     // tan(theta/4) n for the relative rotation theta n from T to U (G above); forces
  double length = 0, lengthSquared = 0;
  Matrix3d E;                   // element frame [e1 e2 e3]
  Vector3d n;                   // e1 + r1, the direction of Crisfield's correction
  double kappa[3] = {0, 0, 0};  // [1], [2]: r2 . e1, r3 . e1, the size of the correction
  Vector3d kappaOnGamma[3];  // [1], [2]: r_i x e1, kappa_i's gradient on dgamma (de1: r_i); forces
};

// Crisfield's mean rotation as the oracle takes it, the normalised sum of the nodal quaternions
// (q2 on q1's side), and the w of its spin. Seen from the mean, the nodes sit at h* and h,
// h = [c, v] the half relative rotation (h h = q2 q1*); spun, they become exp(alpha) h* and
// exp(beta) h, and expanding their normalised sum exp(gamma) to second order gives, with
// sigma = alpha + beta, delta = beta - alpha and w = v / c,
//   gamma = sigma/2 + 1/2 delta x w
//           - (delta.sigma) w/8 + (delta.w) sigma/8 + (delta.w)(delta x w)/8 + O(|a|^3).
// The first line is G; the second is used by addMeanRotationSecondOrder.
template <Use use>
void setMeanRotation(const Eigen::Quaterniond& q1, const Eigen::Quaterniond& q2, Geometry& g) {
  const Eigen::Vector4d sum = q1.coeffs() + q2.coeffs();
  g.R = Eigen::Quaterniond(sum / sum.norm()).toRotationMatrix();
  if constexpr (use == Use::forces) {
    // q2 q1* = [cos(theta/2), sin(theta/2) n], with cos(theta/2) = q1 . q2 >= 0.
    const Eigen::Quaterniond relative = q2 * q1.conjugate();
    g.w = relative.vec() / (1.0 + relative.w());
  }
}

// Not inlined (as setSection): inlined into evaluateCorotationalElement, the only caller of their
// force versions, the two cost it more in spills than their calls do (2.4k instructions per J-lay
// step, callgrind).
template <Use use>
[[gnu::noinline]] Geometry elementGeometry(const ElementNodes& nodes) {
  Geometry g;
  g.T = nodes.q1.toRotationMatrix();
  g.U = nodes.q2.toRotationMatrix();
  // q and -q are one rotation; the mean needs the pair on the same side.
  const Eigen::Quaterniond q2 =
      nodes.q1.dot(nodes.q2) < 0 ? Eigen::Quaterniond(-nodes.q2.coeffs()) : nodes.q2;
  setMeanRotation<use>(nodes.q1, q2, g);

  const Vector3d chord = nodes.x2 - nodes.x1;
  g.lengthSquared = chord.squaredNorm();
  g.length = std::sqrt(g.lengthSquared);
  const Vector3d e1 = chord / g.length;
  g.n = e1 + g.R.col(0);
  g.E.col(0) = e1;
  for (int i = 1; i < 3; ++i) {
    const Vector3d r = g.R.col(i);
    g.kappa[i] = r.dot(e1);
    g.E.col(i) = r - (0.5 * g.kappa[i]) * g.n;
    if constexpr (use == Use::forces) g.kappaOnGamma[i] = r.cross(e1);
  }
  return g;
}

// A v = (v - e1 (e1 . v)) / L: the chord direction's derivative de1/dc applied to v (A is
// symmetric, so this also pulls a weight on de1 back to the chord).
inline Vector3d chordProjection(const Geometry& g, const Vector3d& v) {
  const Vector3d e1 = g.E.col(0);
  return (v - e1.dot(v) * e1) / g.length;
}

// A X.
inline Matrix3d chordProjectionColumns(const Geometry& g, const Matrix3d& X) {
  Matrix3d r;
  for (int j = 0; j < 3; ++j) r.col(j) = chordProjection(g, X.col(j));
  return r;
}

// The twice-sines of (3) at one node with axes X = [x1 x2 x3] (T or U): [s_psi, s_theta, s_phi].
inline Vector3d twiceSines(const Matrix3d& E, const Matrix3d& X) {
  return {E.col(2).dot(X.col(1)) - X.col(2).dot(E.col(1)),
          X.col(2).dot(E.col(0)) - E.col(2).dot(X.col(0)),
          E.col(1).dot(X.col(0)) - X.col(1).dot(E.col(0))};
}

// ---------------------------------------------------------------------------------------------
// Residual.

// A first derivative in the frame variables, the nodal spins left out:
// d(.) = onE1 . de1 + onGamma . dgamma.
struct FrameGradient {
  Vector3d onE1, onGamma;
};

// d(e_i . v) for i = 2, 3 and a vector v held fixed: e_i moves with r_i, with kappa_i = r_i . e1
// and with n = e1 + r1, where dr_j = dgamma x r_j. (d(e1 . v) = v . de1.)
inline FrameGradient correctedAxisDotGradient(const Geometry& g, int i, const Vector3d& v) {
  const Vector3d r = g.R.col(i);
  const double nv = g.n.dot(v), kappa = g.kappa[i];
  return {-0.5 * (nv * r + kappa * v),
          r.cross(v) - 0.5 * (nv * g.kappaOnGamma[i] + kappa * g.R.col(0).cross(v))};
}

// sum_k lambda_k s_k over one node's three twice-sines equals sum_i e_i . p_i with
// p_i = sum_j W_ij x_j and W = ~lambda (read off (3)); the columns of the result are the p_i.
inline Matrix3d weightedAxes(const Matrix3d& X, const Vector3d& lambda) {
  Matrix3d P;
  P.col(0) = lambda[1] * X.col(2) - lambda[2] * X.col(1);
  P.col(1) = lambda[2] * X.col(0) - lambda[0] * X.col(2);
  P.col(2) = lambda[0] * X.col(1) - lambda[1] * X.col(0);
  return P;
}

// The frame part of the gradient of Phi = sum_i e_i . p_i.
inline FrameGradient weightedFrameGradient(const Geometry& g, const Matrix3d& p) {
  FrameGradient sum{p.col(0), Vector3d::Zero()};
  for (int i = 1; i < 3; ++i) {
    const FrameGradient d = correctedAxisDotGradient(g, i, p.col(i));
    sum.onE1 += d.onE1;
    sum.onGamma += d.onGamma;
  }
  return sum;
}

// Phi's gradient on one node's spin: sum_i P_i x e_i over that node's weights (the axes turn,
// d(e . x) = (x x e) . dspin).
inline Vector3d weightsMoment(const Matrix3d& E, const Matrix3d& P) {
  return P.col(0).cross(E.col(0)) + P.col(1).cross(E.col(1)) + P.col(2).cross(E.col(2));
}

// The gradient in a = [c, alpha, beta]: de1 = A dc and dgamma = G [dalpha; dbeta], with
// G^T = [(I - ~w)/2; (I + ~w)/2].
inline Vector9d toVariables(const Geometry& g, const FrameGradient& f, const Vector3d& onAlpha,
                            const Vector3d& onBeta) {
  const Vector3d wb = g.w.cross(f.onGamma);
  Vector9d r;
  r.head<3>() = chordProjection(g, f.onE1);
  r.segment<3>(3) = 0.5 * (f.onGamma - wb) + onAlpha;
  r.tail<3>() = 0.5 * (f.onGamma + wb) + onBeta;
  return r;
}

// asin(x) for |x| <= 1/8 (7 degrees), where the sines of the local rotations stay for a mesh fine
// enough to follow the pipe's curvature: the Taylor series to x^17, whose omitted terms sum to less
// than 1e-18 of x, within an ulp of libm's asin at a third of its instructions and no call. For a
// double or, element by element, an array. Always inlined: as a call its array goes through memory
// and the call costs more than the series.
template <typename T>
[[gnu::always_inline]] inline T asinSeries(const T& x) {
  // The series' coefficients (2n)! / (4^n (n!)^2 (2n + 1)) for n = 8 down to 1, by Horner in x^2.
  const T z = x * x;
  T p = z * (6435.0 / 557056) + 143.0 / 10240;
  p = p * z + 231.0 / 13312;
  p = p * z + 63.0 / 2816;
  p = p * z + 35.0 / 1152;
  p = p * z + 5.0 / 112;
  p = p * z + 3.0 / 40;
  p = p * z + 1.0 / 6;
  return x + x * z * p;
}

// asin(s/2) and (for the forces) its first two derivatives with respect to s for the six
// twice-sines (node 1's psi, theta, phi, then node 2's), with a clear error where a local rotation
// leaves the formulation's range. The sines' largest magnitude decides both the range and whether
// all six take one vector series (as good as always) or each the series or libm's asin.
struct LocalRotations {
  Array6d value, first, second;
};
template <Use use>
inline LocalRotations localRotations(const Array6d& twiceSine) {
  const Array6d x = 0.5 * twiceSine;
  const double largest = x.abs().maxCoeff<Eigen::PropagateNaN>();
  if (!(largest < 1.0))
    throw std::domain_error("corotational element: local rotation beyond 90 degrees");
  LocalRotations r;
  r.value = largest <= 0.125 ? asinSeries(x) : x.unaryExpr([](double v) {
    return std::abs(v) <= 0.125 ? asinSeries(v) : std::asin(v);
  });
  if constexpr (use == Use::forces) {
    const Array6d c2 = 1.0 - x * x, d = 1.0 / c2.sqrt();
    r.first = 0.5 * d;
    r.second = 0.25 * x * d / c2;
  }
  return r;
}

// K_l of (5) applied to d_l: it couples only psi1 with psi2, theta1 with theta2 and phi1 with
// phi2, and u_l with nothing.
inline Vector7d localStiffnessTimes(const BeamStiffness& k, double restLength, const Vector7d& d) {
  const double ga = k.GJ / restLength, ei = k.EI / restLength, ea = k.EA / restLength;
  Vector7d f;
  f[0] = ga * (d[0] - d[4]);
  f[4] = -f[0];
  for (int i = 1; i < 3; ++i) {
    f[i] = ei * (4 * d[i] + 2 * d[i + 4]);
    f[i + 4] = ei * (2 * d[i] + 4 * d[i + 4]);
  }
  f[3] = ea * d[3];
  return f;
}

// ---------------------------------------------------------------------------------------------
// Tangent.

// The rows of S but the length's, in the frame variables: for each of the six twice-sines (node
// 1's psi, theta, phi, then node 2's) its gradient on [de1; dgamma], and on its own node's spin.
struct TwiceSineGradients {
  Matrix6d onFrame;          // column k: twice-sine k's
  Matrix3d onAlpha, onBeta;  // columns: node 1's on dalpha, node 2's on dbeta
};

// One node's three (axes X = [x1 x2 x3]): s_psi = e3 . x2 - e2 . x3, s_theta = e1 . x3 - e3 . x1,
// s_phi = e2 . x1 - e1 . x2. By correctedAxisDotGradient, e_i . x (i = 2, 3) has
// -1/2 ((n . x) r_i + kappa_i x) on de1 and r_i x x - 1/2 ((n . x) k_i + kappa_i r1 x x) on dgamma
// (k_i = r_i x e1), written out here to share the cross products; e1 . x has x on de1.
void setNodeTwiceSineGradients(const Geometry& g, const Matrix3d& X, int node,
                               TwiceSineGradients& s) {
  const Matrix3d& E = g.E;
  const Vector3d r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
  const Vector3d x1 = X.col(0), x2 = X.col(1), x3 = X.col(2);
  const Vector3d &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
  const double kappa2 = g.kappa[1], kappa3 = g.kappa[2];
  const double n1 = g.n.dot(x1), n2 = g.n.dot(x2), n3 = g.n.dot(x3);
  const Vector3d r1x1 = r1.cross(x1);
  auto onE1 = s.onFrame.block<3, 3>(0, 3 * node);
  auto onGamma = s.onFrame.block<3, 3>(3, 3 * node);
  onE1.col(0) = 0.5 * (n3 * r2 + kappa2 * x3 - n2 * r3 - kappa3 * x2);
  onE1.col(1) = x3 + 0.5 * (n1 * r3 + kappa3 * x1);
  onE1.col(2) = -x2 - 0.5 * (n1 * r2 + kappa2 * x1);
  onGamma.col(0) = r3.cross(x2) - r2.cross(x3) +
                   0.5 * (n3 * k2 - n2 * k3 + r1.cross(kappa2 * x3 - kappa3 * x2));
  onGamma.col(1) = x1.cross(r3) + 0.5 * (n1 * k3 + kappa3 * r1x1);
  onGamma.col(2) = r2.cross(x1) - 0.5 * (n1 * k2 + kappa2 * r1x1);
  Matrix3d& spin = node == 0 ? s.onAlpha : s.onBeta;
  spin.col(0) = x2.cross(E.col(2)) - x3.cross(E.col(1));
  spin.col(1) = x3.cross(E.col(0)) - x1.cross(E.col(2));
  spin.col(2) = x1.cross(E.col(1)) - x2.cross(E.col(0));
}

// The 12x12 symmetric matrix of second-order terms over the frame variables
// v = [de1, dgamma, dalpha, dbeta] in 3x3 blocks, named by row and column variable (e, g, a, b);
// those below the diagonal are the transposes of these.
struct FrameHessian {
  Matrix3d ee, eg, ea, eb, gg, ga, gb, aa, ab, bb;
};

// S^T (D K_l D + diag(f d'')) S over the six twice-sines (the length's row of S, decoupled from
// them, is addChordTerms'). The middle matrix M couples s_k of node 1 only with s_k of node 2
// (K_l's pairs): (M s)_j = m11_j s_j + m12_j s_j', (M s)_j' = m12_j s_j + m22_j s_j', j' the
// same twice-sine at node 2. A twice-sine turns only its own node's axes, so the spin blocks
// take only the pairs' own entries.
FrameHessian firstDerivativeProducts(const TwiceSineGradients& s, const BeamStiffness& k,
                                     double restLength, const double first[6],
                                     const double second[6], const double force[6]) {
  const double ga = k.GJ / restLength, ei = k.EI / restLength;
  const double own[3] = {ga, 4 * ei, 4 * ei}, mutual[3] = {-ga, 2 * ei, 2 * ei};
  Vector3d m11, m12, m22;
  for (int j = 0; j < 3; ++j) {
    const int l = j + 3;
    m11[j] = first[j] * first[j] * own[j] + force[j] * second[j];
    m22[j] = first[l] * first[l] * own[j] + force[l] * second[l];
    m12[j] = first[j] * first[l] * mutual[j];
  }
  const Matrix6d& x = s.onFrame;
  Matrix6d Mx;  // M applied to the twice-sines
  Mx.leftCols<3>() = x.leftCols<3>() * m11.asDiagonal() + x.rightCols<3>() * m12.asDiagonal();
  Mx.rightCols<3>() = x.leftCols<3>() * m12.asDiagonal() + x.rightCols<3>() * m22.asDiagonal();
  const Matrix3d alpha11 = s.onAlpha * m11.asDiagonal(), alpha12 = s.onAlpha * m12.asDiagonal();
  const Matrix3d beta22 = s.onBeta * m22.asDiagonal();
  FrameHessian F;
  F.ee = timesTransposed(x.topRows<3>(), Mx.topRows<3>());
  const Matrix63 onGamma = timesTransposed(x, Mx.bottomRows<3>());  // [eg; gg]
  const Matrix63 onAlpha = timesTransposed(Mx.leftCols<3>(), s.onAlpha);  // [ea; ga]
  const Matrix63 onBeta = timesTransposed(Mx.rightCols<3>(), s.onBeta);   // [eb; gb]
  F.eg = onGamma.topRows<3>();
  F.gg = onGamma.bottomRows<3>();
  F.ea = onAlpha.topRows<3>();
  F.ga = onAlpha.bottomRows<3>();
  F.eb = onBeta.topRows<3>();
  F.gb = onBeta.bottomRows<3>();
  F.aa = timesTransposed(alpha11, s.onAlpha);
  F.ab = timesTransposed(alpha12, s.onBeta);
  F.bb = timesTransposed(beta22, s.onBeta);
  return F;
}

// The part of <e''; p> bilinear in the frame variables (e1's own curvature is addChordTerms', the
// second-order part of gamma addMeanRotationSecondOrder's). e_i = r_i - 1/2 kappa_i n with
// kappa_i = r_i . e1 and mu_i = p_i . n passes its weight on to r_j (rho_j), and the mean
// rotation's curvature sum_j rho_j . r_j'' adds sym(M) to gg with M = sum_j rho_j r_j^T
// - (rho_j . r_j) I; the products of the first derivatives of kappa_i and mu_i
// (kappa' = [r_i, r_i x e1], mu' = [p_i, r1 x p_i] on [de1, dgamma]) and mu_i times the cross term
// of kappa_i'' (de1 . dr_i, dr_i = dgamma x r_i) give the rest.
void addFrameCurvature(const Geometry& g, const Matrix3d& p, FrameHessian& F) {
  const Vector3d e1 = g.E.col(0), r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
  const Vector3d p2 = p.col(1), p3 = p.col(2);
  const Vector3d &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
  const Vector3d m2 = r1.cross(p2), m3 = r1.cross(p3);  // mu_i's gradients on dgamma
  const double mu2 = p2.dot(g.n), mu3 = p3.dot(g.n);
  const Vector3d rho1 = -0.5 * (g.kappa[1] * p2 + g.kappa[2] * p3);
  const Vector3d rho2 = p2 - (0.5 * mu2) * e1, rho3 = p3 - (0.5 * mu3) * e1;
  // Column by column: C = sum_i r_i p_i^T, V = sum_i r_i m_i^T + p_i k_i^T and
  // N = sum_j rho_j r_j^T - sum_i k_i m_i^T (i = 2, 3).
  Matrix3d C, V, N;
  for (int j = 0; j < 3; ++j) {
    C.col(j) = p2[j] * r2 + p3[j] * r3;
    V.col(j) = m2[j] * r2 + m3[j] * r3 + k2[j] * p2 + k3[j] * p3;
    N.col(j) = r1[j] * rho1 + r2[j] * rho2 + r3[j] * rho3 - m2[j] * k2 - m3[j] * k3;
  }
  F.ee -= 0.5 * (C + C.transpose());
  F.eg -= 0.5 * V;
  addCrossMatrix((0.5 * mu2) * r2 + (0.5 * mu3) * r3, F.eg);
  F.gg += 0.5 * (N + N.transpose());
  F.gg.diagonal().array() -= rho1.dot(r1) + rho2.dot(r2) + rho3.dot(r3);
}

// e'^T p' for one node's weights P (p_i' = -~P_i dspin): with de_i = D_i^a de1 + D_i^b dgamma it
// adds Y = -sum_i D_i^a^T ~P_i to the block of de1 and that node's spin (eSpin: F_ea or F_eb)
// and Z = -sum_i D_i^b^T ~P_i to the block of dgamma and the spin (gSpin: F_ga or F_gb):
// D_1^a = I, D_1^b = 0 and, for i = 2, 3, D_i^a = -1/2 (n r_i^T + kappa_i I),
// D_i^b = -~r_i - 1/2 n (r_i x e1)^T + 1/2 kappa_i ~r1. (~a ~b = b a^T - (a . b) I.)
void addNodeCoupling(const Geometry& g, const Matrix3d& P, Matrix3d& eSpin, Matrix3d& gSpin) {
  const Vector3d r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
  const Vector3d P2 = P.col(1), P3 = P.col(2);
  const Vector3d n2 = 0.5 * g.n.cross(P2), n3 = 0.5 * g.n.cross(P3);
  const Vector3d &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
  const Vector3d kappaP = 0.5 * (g.kappa[1] * P2 + g.kappa[2] * P3);
  for (int j = 0; j < 3; ++j) {
    eSpin.col(j) += n2[j] * r2 + n3[j] * r3;
    gSpin.col(j) += n2[j] * k2 + n3[j] * k3 - r2[j] * P2 - r3[j] * P3 + r1[j] * kappaP;
  }
  addCrossMatrix(kappaP - P.col(0), eSpin);
  gSpin.diagonal().array() += r2.dot(P2) + r3.dot(P3) - r1.dot(kappaP);
}

// <x''; y> for x = exp(~alpha) P at alpha = 0, summed over three pairs (columns of P and Y):
// d2(y . (P + alpha x P + 1/2 alpha x (alpha x P))) = sym(y P^T) - (y . P) I.
inline void addNodalAxesCurvature(const Matrix3d& Y, const Matrix3d& P, Matrix3d& H) {
  const Matrix3d YP = timesTransposed(Y, P);
  H += 0.5 * (YP + YP.transpose());
  H.diagonal().array() -= Y.col(0).dot(P.col(0)) + Y.col(1).dot(P.col(1)) + Y.col(2).dot(P.col(2));
}

// Phi'' (lambda frozen; see the file comment) but the second derivatives of e1 and gamma
// themselves, P and Q the two nodes' weights.
void addTwiceSineCurvature(const Geometry& g, const Matrix3d& P, const Matrix3d& Q,
                           FrameHessian& F) {
  addFrameCurvature(g, P + Q, F);    // <e_i''; p_i>
  addNodeCoupling(g, P, F.ea, F.ga);  // e'^T p' + p'^T e'
  addNodeCoupling(g, Q, F.eb, F.gb);
  addNodalAxesCurvature(g.E, P, F.aa);  // <p_i''; e_i>
  addNodalAxesCurvature(g.E, Q, F.bb);
}

// The symmetric Hessian over [c, alpha, beta] in 3x3 blocks; those below the diagonal are the
// transposes of these.
struct Hessian {
  Matrix3d cc, ca, cb, aa, ab, bb;
};

// H = B^T F B for [de1; dgamma; dalpha; dbeta] = B [dc; dalpha; dbeta]: de1 = A dc and
// dgamma = G_alpha dalpha + G_beta dbeta with G_alpha = (I + W)/2, G_beta = (I - W)/2, W = ~w
// (so G_alpha^T = G_beta). So H_ca = A (F_eg G_alpha + F_ea), and e.g.
// H_aa = G_alpha^T F_gg G_alpha + G_alpha^T F_ga + F_ga^T G_alpha + F_aa, where with K = F_gg W
// and W F_gg = -K^T (F_gg is symmetric) G_alpha^T F_gg G_alpha = (F_gg + K + K^T - W K)/4 and
// G_alpha^T F_ga + F_ga^T G_alpha = sym(F_ga - W F_ga).
Hessian chainRule(const Geometry& g, const FrameHessian& F) {
  const Vector3d& w = g.w;
  Hessian H;
  H.cc = chordProjectionColumns(g, chordProjectionColumns(g, F.ee).transpose());  // A ee A
  const Matrix3d egW = crossRows(F.eg, w);
  H.ca = chordProjectionColumns(g, 0.5 * (F.eg + egW) + F.ea);
  H.cb = chordProjectionColumns(g, 0.5 * (F.eg - egW) + F.eb);
  const Matrix3d K = crossRows(F.gg, w), WK = crossColumns(w, K);
  const Matrix3d Wga = crossColumns(w, F.ga), Wgb = crossColumns(w, F.gb);
  H.aa = 0.25 * (F.gg + K + K.transpose() - WK) + F.aa;
  H.aa += 0.5 * (F.ga - Wga + F.ga.transpose() - Wga.transpose());
  H.ab = 0.25 * (F.gg - K + K.transpose() + WK) + F.ab;
  H.ab += 0.5 * (F.gb - Wgb + F.ga.transpose() + Wga.transpose());
  H.bb = 0.25 * (F.gg - K - K.transpose() - WK) + F.bb;
  H.bb += 0.5 * (F.gb + Wgb + F.gb.transpose() + Wgb.transpose());
  return H;
}

// The chord-chord terms of L and e1 alone: EA/L0 e1 e1^T from the length's row [e1 0 0] of S,
// N d2L = N A, and <e1''; p> = d2(p . c/|c|)/dc2 = -(p e1^T + e1 p^T + (p . e1)(I - 3 e1 e1^T))/L^2
// for the weight p on de1 (the gradient's onE1).
inline void addChordTerms(const Geometry& g, double axialStiffness, double axialForce,
                          const Vector3d& p, Hessian& H) {
  const Vector3d e1 = g.E.col(0);
  const double pe = p.dot(e1) / g.lengthSquared, nl = axialForce / g.length;
  const Vector3d q = p / g.lengthSquared;
  H.cc.noalias() += ((axialStiffness - nl + 3.0 * pe) * e1 - q) * e1.transpose();
  H.cc.noalias() -= e1 * q.transpose();
  H.cc.diagonal().array() += nl - pe;
}

// d2(m . gamma2) over (alpha, beta), m the weight on dgamma (the gradient's onGamma):
// m . gamma2 = delta^T Am sigma + delta^T Bm delta with Am = (w m^T - (m.w) I)/8 and
// Bm = w (w x m)^T / 8 (setMeanRotation); alpha = (sigma - delta)/2, beta = (sigma + delta)/2
// gives the blocks.
inline void addMeanRotationSecondOrder(const Geometry& g, const Vector3d& m, Hessian& H) {
  const Vector3d w8 = g.w / 8.0, wxm = g.w.cross(m);
  Matrix3d Am = w8 * m.transpose();
  Am.diagonal().array() -= m.dot(w8);
  Matrix3d B = w8 * wxm.transpose();
  B += B.transpose().eval();
  const Matrix3d Aa = Am + Am.transpose(), Ad = Am.transpose() - Am;
  H.aa += B - Aa;
  H.bb += B + Aa;
  H.ab += Ad - B;
}

// The tangent in [u1 w1 u2 w2] from H over [c, alpha, beta]: the chord block enters with the
// signs of c = u2 - u1.
void scatterTangent(const Hessian& H, Eigen::Matrix<double, 12, 12, Eigen::RowMajor>& t) {
  t.block<3, 3>(0, 0) = H.cc;
  t.block<3, 3>(0, 6) = -H.cc;
  t.block<3, 3>(6, 0) = -H.cc;
  t.block<3, 3>(6, 6) = H.cc;
  t.block<3, 3>(0, 3) = -H.ca;
  t.block<3, 3>(6, 3) = H.ca;
  t.block<3, 3>(3, 0) = -H.ca.transpose();
  t.block<3, 3>(3, 6) = H.ca.transpose();
  t.block<3, 3>(0, 9) = -H.cb;
  t.block<3, 3>(6, 9) = H.cb;
  t.block<3, 3>(9, 0) = -H.cb.transpose();
  t.block<3, 3>(9, 6) = H.cb.transpose();
  t.block<3, 3>(3, 3) = H.aa;
  t.block<3, 3>(3, 9) = H.ab;
  t.block<3, 3>(9, 3) = H.ab.transpose();
  t.block<3, 3>(9, 9) = H.bb;
}

constexpr int kLocalIndex[6] = {0, 1, 2, 4, 5, 6};  // of the rotational DOF in d_l

// Local DOF (3) of geometry g and their forces; u_l = L - L0 written so that small elongations
// keep their digits. Returns the rotational DOF with (for the forces) their first and second
// derivatives with respect to the twice-sines, node 1 then 2.
template <Use use>
[[gnu::noinline]] LocalRotations setSection(const Geometry& g, double restLength,
                                            const BeamStiffness& k, CorotationalSection& out) {
  Array6d twiceSine;
  twiceSine.head<3>() = twiceSines(g.E, g.T).array();
  twiceSine.tail<3>() = twiceSines(g.E, g.U).array();
  const LocalRotations d = localRotations<use>(twiceSine);
  out.localDeformation.head<3>() = d.value.head<3>();
  out.localDeformation.tail<3>() = d.value.tail<3>();
  out.localDeformation[3] =
      (g.lengthSquared - restLength * restLength) / (g.length + restLength);
  out.localForce = localStiffnessTimes(k, restLength, out.localDeformation);
  out.frame = g.E;
  out.length = g.length;
  return d;
}

}  // namespace

CorotationalSection evaluateCorotationalSection(const ElementNodes& nodes, double restLength,
                                                const BeamStiffness& k) {
  CorotationalSection out;
  setSection<Use::section>(elementGeometry<Use::section>(nodes), restLength, k, out);
  return out;
}

CorotationalResponse evaluateCorotationalElement(const ElementNodes& nodes, double restLength,
                                                 const BeamStiffness& k, bool wantTangent) {
  const Geometry g = elementGeometry<Use::forces>(nodes);
  CorotationalResponse out;
  const LocalRotations d = setSection<Use::forces>(g, restLength, k, out);
  const double* first = d.first.data();

  // F = gradient of Phi + N L, lambda = d' f, N = f_axial; mapped to the twelve nodal DOF
  // [u1 w1 u2 w2] (the chord change is u2 - u1).
  double force[6];
  for (int j = 0; j < 6; ++j) force[j] = out.localForce[kLocalIndex[j]];
  const Matrix3d P =
      weightedAxes(g.T, {first[0] * force[0], first[1] * force[1], first[2] * force[2]});
  const Matrix3d Q =
      weightedAxes(g.U, {first[3] * force[3], first[4] * force[4], first[5] * force[5]});
  const FrameGradient f = weightedFrameGradient(g, P + Q);
  const double axialForce = out.localForce[3];
  Vector9d gradient = toVariables(g, f, weightsMoment(g.E, P), weightsMoment(g.E, Q));
  gradient.head<3>() += axialForce * g.E.col(0);
  out.force.head<3>() = -gradient.head<3>();
  out.force.segment<3>(3) = gradient.segment<3>(3);
  out.force.segment<3>(6) = gradient.head<3>();
  out.force.tail<3>() = gradient.tail<3>();
  if (!wantTangent) return out;

  // H = S^T (D K_l D + diag(f d'')) S + Phi'' + N d2L (file comment).
  TwiceSineGradients s;
  setNodeTwiceSineGradients(g, g.T, 0, s);
  setNodeTwiceSineGradients(g, g.U, 1, s);
  FrameHessian F = firstDerivativeProducts(s, k, restLength, first, d.second.data(), force);
  addTwiceSineCurvature(g, P, Q, F);
  Hessian H = chainRule(g, F);
  addChordTerms(g, k.EA / restLength, axialForce, f.onE1, H);
  addMeanRotationSecondOrder(g, f.onGamma, H);
  scatterTangent(H, out.tangent);
  // Spins do not commute: the moment at the spun triad exp(~b) T, differentiated with respect to b,
  // picks up -1/2 ~m besides the Hessian (from exp(~a) exp(~b) = exp(~(a + b + a x b / 2 + ...))).
  // This is what makes the corotational tangent non-symmetric away from equilibrium.
  addCrossMatrix(-0.5 * out.force.segment<3>(3), out.tangent.block<3, 3>(3, 3));
  addCrossMatrix(-0.5 * out.force.segment<3>(9), out.tangent.block<3, 3>(9, 9));
  return out;
}

}  // namespace pipelay
