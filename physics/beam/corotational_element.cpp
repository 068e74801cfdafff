// The corotational element of formulation.md §1 with its internal force and exact consistent
// tangent by the analytic chain rule.
//
// The function computed is the one of the automatic-differentiation oracle
// (corotational_element_reference.cpp), to round-off: the same element frame (chord and the
// normalised quaternion sum as mean rotation, Crisfield's e2, e3), the same local DOF (arcsines of
// (3)), the same strain energy 1/2 d_l^T K_l d_l. Only the way its first and second derivatives are
// obtained differs: the oracle carries a 9x9 Hessian through every one of a few hundred arithmetic
// operations; here the derivatives are assembled from a handful of closed-form pieces, about 50
// times faster (0.54 us against 27 us with the tangent, one element at a time; 0.135 us per
// element eight at a time; tools/benchmarks/element_benchmark.cpp).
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
//
// Eight elements at once. The kernel is written once over the scalar S: double for one element,
// Lanes (lanes.h) for eight, one per lane, every operation then an 8-wide instruction. The few
// decisions on data (the quaternions' side, the arcsine's range) are made lane by lane with
// selects, or for all lanes when they agree.
#include "beam/corotational_element.h"

#include <cmath>
#include <stdexcept>

#include "vector3.h"

namespace pipelay {

namespace {

// What an evaluation reads: the local state alone (evaluateCorotationalSection), or also what the
// nodal forces and the tangent take, the spin terms of the geometry and the derivatives of the
// local rotations.
enum class Use { section, forces };

constexpr int kLocalIndex[6] = {0, 1, 2, 4, 5, 6};  // of the rotational DOF in d_l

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

// asin of each value: the series where it holds, else libm's.
inline double asinWide(double v) { return std::abs(v) <= 0.125 ? asinSeries(v) : std::asin(v); }
inline Lanes asinWide(const Lanes& v) {
  Lanes r;
  for (int i = 0; i < Lanes::kCount; ++i) r.set(i, asinWide(v[i]));
  return r;
}

// Where the half twice-sines x lie: any |x| >= 1 or NaN (past 90 degrees: unusable), or all
// |x| <= 1/8 (the arcsine series holds for all of them).
struct SineRange {
  bool unusable, series;
};
inline SineRange rangeOf(const Eigen::Array<double, 6, 1>& x) {
  const double largest = x.abs().maxCoeff<Eigen::PropagateNaN>();
  return {!(largest < 1.0), largest <= 0.125};
}
inline SineRange rangeOf(const Eigen::Array<Lanes, 6, 1>& x) {
  const Lanes first = abs(x[0]);
  Lanes::Mask usable = first < Lanes(1.0), series = first <= Lanes(0.125);
  for (int k = 1; k < 6; ++k) {
    const Lanes magnitude = abs(x[k]);
    usable &= magnitude < Lanes(1.0);  // false for NaN
    series &= magnitude <= Lanes(0.125);
  }
  return {!all(usable), all(series)};
}

// a where test < 0, else b.
inline double ifNegative(double test, double a, double b) { return test < 0 ? a : b; }
inline Lanes ifNegative(const Lanes& test, const Lanes& a, const Lanes& b) {
  return select(test < Lanes(0.0), a, b);
}

template <typename S>
struct Kernel {
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Vector4 = Eigen::Matrix<S, 4, 1>;
  using Vector9 = Eigen::Matrix<S, 9, 1>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Matrix6 = Eigen::Matrix<S, 6, 6>;
  using Matrix63 = Eigen::Matrix<S, 6, 3>;
  using Array6 = Eigen::Array<S, 6, 1>;
  using Quaternion = Eigen::Quaternion<S>;
  using Nodes = ElementNodesOf<S>;
  using Stiffness = BeamStiffnessOf<S>;
  using Section = CorotationalSectionOf<S>;
  using Response = CorotationalResponseOf<S>;

  // m += ~v, the cross-product matrix (~v x = v x x), into any 3x3 matrix or block.
  template <typename Block>
  static void addCrossMatrix(const Vector3& v, Block&& m) {
    m(0, 1) -= v.z();
    m(0, 2) += v.y();
    m(1, 0) += v.z();
    m(1, 2) -= v.x();
    m(2, 0) -= v.y();
    m(2, 1) += v.x();
  }

  // X ~w: every row of X crossed with w.
  static Matrix3 crossRows(const Matrix3& X, const Vector3& w) {
    Matrix3 r;
    for (int i = 0; i < 3; ++i) r.row(i) = X.row(i).cross(w.transpose());
    return r;
  }

  // L R^T = sum_k L_k R_k^T over the columns of an m x n and a 3 x n matrix.
  template <typename Left, typename Right>
  static Eigen::Matrix<S, Left::RowsAtCompileTime, 3> timesTransposed(const Left& L,
                                                                      const Right& R) {
    Eigen::Matrix<S, Left::RowsAtCompileTime, 3> r;
    for (int j = 0; j < 3; ++j) r.col(j).noalias() = L * R.row(j).transpose();
    return r;
  }

  // The element's configuration at a = 0. Arrays count from 0 where the formulas count from 1:
  // E.col(0) is e1, R.col(1) is r2, kappa[2] is kappa_3.
  struct Geometry {
    Matrix3 T, U;  // nodal triads [t1 t2 t3], [u1 u2 u3]
    Matrix3 R;     // mean rotation [r1 r2 r3]
    Vector3 w;     // tan(theta/4) n for the relative rotation theta n from T to U (G above); forces
    S length = S(0), lengthSquared = S(0);
    Matrix3 E;                                // element frame [e1 e2 e3]
    Vector3 n;                                // e1 + r1, the direction of Crisfield's correction
    S kappa[3] = {S(0), S(0), S(0)};          // [1], [2]: r2 . e1, r3 . e1, the size of the correction
    Vector3 kappaOnGamma[3];  // [1], [2]: r_i x e1, kappa_i's gradient on dgamma (de1: r_i); forces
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
  static void setMeanRotation(const Quaternion& q1, const Quaternion& q2, Geometry& g) {
    const Vector4 sum = q1.coeffs() + q2.coeffs();
    g.R = Quaternion(sum / sum.norm()).toRotationMatrix();
    if constexpr (use == Use::forces) {
      // q2 q1* = [cos(theta/2), sin(theta/2) n], with cos(theta/2) = q1 . q2 >= 0.
      const Quaternion relative = q2 * q1.conjugate();
      g.w = relative.vec() / (1.0 + relative.w());
    }
  }

  // Not inlined (as setSection): inlined into evaluateCorotationalElement, the only caller of their
  // force versions, the two cost it more in spills than their calls do (2.4k instructions per J-lay
  // step, callgrind).
  template <Use use>
  [[gnu::noinline]] static Geometry elementGeometry(const Nodes& nodes) {
    using std::sqrt;
    Geometry g;
    g.T = nodes.q1.toRotationMatrix();
    g.U = nodes.q2.toRotationMatrix();
    // q and -q are one rotation; the mean needs the pair on the same side.
    const S side = nodes.q1.dot(nodes.q2);
    Quaternion q2;
    for (int i = 0; i < 4; ++i)
      q2.coeffs()[i] = ifNegative(side, -nodes.q2.coeffs()[i], nodes.q2.coeffs()[i]);
    setMeanRotation<use>(nodes.q1, q2, g);

    const Vector3 chord = nodes.x2 - nodes.x1;
    g.lengthSquared = chord.squaredNorm();
    g.length = sqrt(g.lengthSquared);
    const Vector3 e1 = chord / g.length;
    g.n = e1 + g.R.col(0);
    g.E.col(0) = e1;
    for (int i = 1; i < 3; ++i) {
      const Vector3 r = g.R.col(i);
      g.kappa[i] = r.dot(e1);
      g.E.col(i) = r - (0.5 * g.kappa[i]) * g.n;
      if constexpr (use == Use::forces) g.kappaOnGamma[i] = r.cross(e1);
    }
    return g;
  }

  // A v = (v - e1 (e1 . v)) / L: the chord direction's derivative de1/dc applied to v (A is
  // symmetric, so this also pulls a weight on de1 back to the chord).
  static Vector3 chordProjection(const Geometry& g, const Vector3& v) {
    const Vector3 e1 = g.E.col(0);
    return (v - e1.dot(v) * e1) / g.length;
  }

  // A X.
  static Matrix3 chordProjectionColumns(const Geometry& g, const Matrix3& X) {
    Matrix3 r;
    for (int j = 0; j < 3; ++j) r.col(j) = chordProjection(g, X.col(j));
    return r;
  }

  // The twice-sines of (3) at one node with axes X = [x1 x2 x3] (T or U): [s_psi, s_theta, s_phi].
  static Vector3 twiceSines(const Matrix3& E, const Matrix3& X) {
    return {E.col(2).dot(X.col(1)) - X.col(2).dot(E.col(1)),
            X.col(2).dot(E.col(0)) - E.col(2).dot(X.col(0)),
            E.col(1).dot(X.col(0)) - X.col(1).dot(E.col(0))};
  }

  // -------------------------------------------------------------------------------------------
  // Residual.

  // A first derivative in the frame variables, the nodal spins left out:
  // d(.) = onE1 . de1 + onGamma . dgamma.
  struct FrameGradient {
    Vector3 onE1, onGamma;
  };

  // d(e_i . v) for i = 2, 3 and a vector v held fixed: e_i moves with r_i, with kappa_i = r_i . e1
  // and with n = e1 + r1, where dr_j = dgamma x r_j. (d(e1 . v) = v . de1.)
  static FrameGradient correctedAxisDotGradient(const Geometry& g, int i, const Vector3& v) {
    const Vector3 r = g.R.col(i);
    const S nv = g.n.dot(v), kappa = g.kappa[i];
    return {-0.5 * (nv * r + kappa * v),
            r.cross(v) - 0.5 * (nv * g.kappaOnGamma[i] + kappa * g.R.col(0).cross(v))};
  }

  // sum_k lambda_k s_k over one node's three twice-sines equals sum_i e_i . p_i with
  // p_i = sum_j W_ij x_j and W = ~lambda (read off (3)); the columns of the result are the p_i.
  static Matrix3 weightedAxes(const Matrix3& X, const Vector3& lambda) {
    Matrix3 P;
    P.col(0) = lambda[1] * X.col(2) - lambda[2] * X.col(1);
    P.col(1) = lambda[2] * X.col(0) - lambda[0] * X.col(2);
    P.col(2) = lambda[0] * X.col(1) - lambda[1] * X.col(0);
    return P;
  }

  // The frame part of the gradient of Phi = sum_i e_i . p_i.
  static FrameGradient weightedFrameGradient(const Geometry& g, const Matrix3& p) {
    FrameGradient sum{p.col(0), Vector3::Zero()};
    for (int i = 1; i < 3; ++i) {
      const FrameGradient d = correctedAxisDotGradient(g, i, p.col(i));
      sum.onE1 += d.onE1;
      sum.onGamma += d.onGamma;
    }
    return sum;
  }

  // Phi's gradient on one node's spin: sum_i P_i x e_i over that node's weights (the axes turn,
  // d(e . x) = (x x e) . dspin).
  static Vector3 weightsMoment(const Matrix3& E, const Matrix3& P) {
    return P.col(0).cross(E.col(0)) + P.col(1).cross(E.col(1)) + P.col(2).cross(E.col(2));
  }

  // The gradient in a = [c, alpha, beta]: de1 = A dc and dgamma = G [dalpha; dbeta], with
  // G^T = [(I - ~w)/2; (I + ~w)/2].
  static Vector9 toVariables(const Geometry& g, const FrameGradient& f, const Vector3& onAlpha,
                             const Vector3& onBeta) {
    const Vector3 wb = g.w.cross(f.onGamma);
    Vector9 r;
    r.template head<3>() = chordProjection(g, f.onE1);
    r.template segment<3>(3) = 0.5 * (f.onGamma - wb) + onAlpha;
    r.template tail<3>() = 0.5 * (f.onGamma + wb) + onBeta;
    return r;
  }

  // asin(s/2) and (for the forces) its first two derivatives with respect to s for the six
  // twice-sines (node 1's psi, theta, phi, then node 2's), with a clear error where a local
  // rotation leaves the formulation's range. The sines' largest magnitude (over all lanes) decides
  // both the range and whether all six take one vector series (as good as always) or each the
  // series or libm's asin.
  struct LocalRotations {
    Array6 value, first, second;
  };
  template <Use use>
  static LocalRotations localRotations(const Array6& twiceSine) {
    const Array6 x = 0.5 * twiceSine;
    const SineRange range = rangeOf(x);
    if (range.unusable)
      throw std::domain_error("corotational element: local rotation beyond 90 degrees");
    LocalRotations r;
    r.value = range.series ? asinSeries(x) : x.unaryExpr([](const S& v) { return asinWide(v); });
    if constexpr (use == Use::forces) {
      const Array6 c2 = 1.0 - x * x, d = c2.sqrt().inverse();
      r.first = 0.5 * d;
      r.second = 0.25 * x * d / c2;
    }
    return r;
  }

  // K_l of (5) applied to d_l: it couples only psi1 with psi2, theta1 with theta2 and phi1 with
  // phi2, and u_l with nothing.
  static Eigen::Matrix<S, 7, 1> localStiffnessTimes(const Stiffness& k, const S& restLength,
                                                    const Eigen::Matrix<S, 7, 1>& d) {
    const S ga = k.GJ / restLength, ei = k.EI / restLength, ea = k.EA / restLength;
    Eigen::Matrix<S, 7, 1> f;
    f[0] = ga * (d[0] - d[4]);
    f[4] = -f[0];
    for (int i = 1; i < 3; ++i) {
      f[i] = ei * (4.0 * d[i] + 2.0 * d[i + 4]);
      f[i + 4] = ei * (2.0 * d[i] + 4.0 * d[i + 4]);
    }
    f[3] = ea * d[3];
    return f;
  }

  // -------------------------------------------------------------------------------------------
  // Tangent.

  // The rows of S but the length's, in the frame variables: for each of the six twice-sines (node
  // 1's psi, theta, phi, then node 2's) its gradient on [de1; dgamma], and on its own node's spin.
  struct TwiceSineGradients {
    Matrix6 onFrame;         // column k: twice-sine k's
    Matrix3 onAlpha, onBeta;  // columns: node 1's on dalpha, node 2's on dbeta
  };

  // One node's three (axes X = [x1 x2 x3]): s_psi = e3 . x2 - e2 . x3, s_theta = e1 . x3 - e3 . x1,
  // s_phi = e2 . x1 - e1 . x2. By correctedAxisDotGradient, e_i . x (i = 2, 3) has
  // -1/2 ((n . x) r_i + kappa_i x) on de1 and r_i x x - 1/2 ((n . x) k_i + kappa_i r1 x x) on dgamma
  // (k_i = r_i x e1), written out here to share the cross products; e1 . x has x on de1.
  static void setNodeTwiceSineGradients(const Geometry& g, const Matrix3& X, int node,
                                        TwiceSineGradients& s) {
    const Matrix3& E = g.E;
    const Vector3 r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
    const Vector3 x1 = X.col(0), x2 = X.col(1), x3 = X.col(2);
    const Vector3 &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
    const S kappa2 = g.kappa[1], kappa3 = g.kappa[2];
    const S n1 = g.n.dot(x1), n2 = g.n.dot(x2), n3 = g.n.dot(x3);
    const Vector3 r1x1 = r1.cross(x1);
    auto onE1 = s.onFrame.template block<3, 3>(0, 3 * node);
    auto onGamma = s.onFrame.template block<3, 3>(3, 3 * node);
    onE1.col(0) = 0.5 * (n3 * r2 + kappa2 * x3 - n2 * r3 - kappa3 * x2);
    onE1.col(1) = x3 + 0.5 * (n1 * r3 + kappa3 * x1);
    onE1.col(2) = -x2 - 0.5 * (n1 * r2 + kappa2 * x1);
    onGamma.col(0) = r3.cross(x2) - r2.cross(x3) +
                     0.5 * (n3 * k2 - n2 * k3 + r1.cross(kappa2 * x3 - kappa3 * x2));
    onGamma.col(1) = x1.cross(r3) + 0.5 * (n1 * k3 + kappa3 * r1x1);
    onGamma.col(2) = r2.cross(x1) - 0.5 * (n1 * k2 + kappa2 * r1x1);
    Matrix3& spin = node == 0 ? s.onAlpha : s.onBeta;
    spin.col(0) = x2.cross(E.col(2)) - x3.cross(E.col(1));
    spin.col(1) = x3.cross(E.col(0)) - x1.cross(E.col(2));
    spin.col(2) = x1.cross(E.col(1)) - x2.cross(E.col(0));
  }

  // The 12x12 symmetric matrix of second-order terms over the frame variables
  // v = [de1, dgamma, dalpha, dbeta] in 3x3 blocks, named by row and column variable (e, g, a, b);
  // those below the diagonal are the transposes of these.
  struct FrameHessian {
    Matrix3 ee, eg, ea, eb, gg, ga, gb, aa, ab, bb;
  };

  // S^T (D K_l D + diag(f d'')) S over the six twice-sines (the length's row of S, decoupled from
  // them, is addChordTerms'). The middle matrix M couples s_k of node 1 only with s_k of node 2
  // (K_l's pairs): (M s)_j = m11_j s_j + m12_j s_j', (M s)_j' = m12_j s_j + m22_j s_j', j' the
  // same twice-sine at node 2. A twice-sine turns only its own node's axes, so the spin blocks
  // take only the pairs' own entries.
  static FrameHessian firstDerivativeProducts(const TwiceSineGradients& s, const Stiffness& k,
                                              const S& restLength, const S first[6],
                                              const S second[6], const S force[6]) {
    const S ga = k.GJ / restLength, ei = k.EI / restLength;
    const S own[3] = {ga, 4.0 * ei, 4.0 * ei}, mutual[3] = {-ga, 2.0 * ei, 2.0 * ei};
    Vector3 m11, m12, m22;
    for (int j = 0; j < 3; ++j) {
      const int l = j + 3;
      m11[j] = first[j] * first[j] * own[j] + force[j] * second[j];
      m22[j] = first[l] * first[l] * own[j] + force[l] * second[l];
      m12[j] = first[j] * first[l] * mutual[j];
    }
    const Matrix6& x = s.onFrame;
    Matrix6 Mx;  // M applied to the twice-sines
    Mx.template leftCols<3>() = x.template leftCols<3>() * m11.asDiagonal() +
                                x.template rightCols<3>() * m12.asDiagonal();
    Mx.template rightCols<3>() = x.template leftCols<3>() * m12.asDiagonal() +
                                 x.template rightCols<3>() * m22.asDiagonal();
    const Matrix3 alpha11 = s.onAlpha * m11.asDiagonal(), alpha12 = s.onAlpha * m12.asDiagonal();
    const Matrix3 beta22 = s.onBeta * m22.asDiagonal();
    FrameHessian F;
    F.ee = timesTransposed(x.template topRows<3>(), Mx.template topRows<3>());
    const Matrix63 onGamma = timesTransposed(x, Mx.template bottomRows<3>());  // [eg; gg]
    const Matrix63 onAlpha = timesTransposed(Mx.template leftCols<3>(), s.onAlpha);  // [ea; ga]
    const Matrix63 onBeta = timesTransposed(Mx.template rightCols<3>(), s.onBeta);   // [eb; gb]
    F.eg = onGamma.template topRows<3>();
    F.gg = onGamma.template bottomRows<3>();
    F.ea = onAlpha.template topRows<3>();
    F.ga = onAlpha.template bottomRows<3>();
    F.eb = onBeta.template topRows<3>();
    F.gb = onBeta.template bottomRows<3>();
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
  // (kappa' = [r_i, r_i x e1], mu' = [p_i, r1 x p_i] on [de1, dgamma]) and mu_i times the cross
  // term of kappa_i'' (de1 . dr_i, dr_i = dgamma x r_i) give the rest.
  static void addFrameCurvature(const Geometry& g, const Matrix3& p, FrameHessian& F) {
    const Vector3 e1 = g.E.col(0), r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
    const Vector3 p2 = p.col(1), p3 = p.col(2);
    const Vector3 &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
    const Vector3 m2 = r1.cross(p2), m3 = r1.cross(p3);  // mu_i's gradients on dgamma
    const S mu2 = p2.dot(g.n), mu3 = p3.dot(g.n);
    const Vector3 rho1 = -0.5 * (g.kappa[1] * p2 + g.kappa[2] * p3);
    const Vector3 rho2 = p2 - (0.5 * mu2) * e1, rho3 = p3 - (0.5 * mu3) * e1;
    // Column by column: C = sum_i r_i p_i^T, V = sum_i r_i m_i^T + p_i k_i^T and
    // N = sum_j rho_j r_j^T - sum_i k_i m_i^T (i = 2, 3).
    Matrix3 C, V, N;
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
  static void addNodeCoupling(const Geometry& g, const Matrix3& P, Matrix3& eSpin,
                              Matrix3& gSpin) {
    const Vector3 r1 = g.R.col(0), r2 = g.R.col(1), r3 = g.R.col(2);
    const Vector3 P2 = P.col(1), P3 = P.col(2);
    const Vector3 n2 = 0.5 * g.n.cross(P2), n3 = 0.5 * g.n.cross(P3);
    const Vector3 &k2 = g.kappaOnGamma[1], &k3 = g.kappaOnGamma[2];
    const Vector3 kappaP = 0.5 * (g.kappa[1] * P2 + g.kappa[2] * P3);
    for (int j = 0; j < 3; ++j) {
      eSpin.col(j) += n2[j] * r2 + n3[j] * r3;
      gSpin.col(j) += n2[j] * k2 + n3[j] * k3 - r2[j] * P2 - r3[j] * P3 + r1[j] * kappaP;
    }
    addCrossMatrix(kappaP - P.col(0), eSpin);
    gSpin.diagonal().array() += r2.dot(P2) + r3.dot(P3) - r1.dot(kappaP);
  }

  // <x''; y> for x = exp(~alpha) P at alpha = 0, summed over three pairs (columns of P and Y):
  // d2(y . (P + alpha x P + 1/2 alpha x (alpha x P))) = sym(y P^T) - (y . P) I.
  static void addNodalAxesCurvature(const Matrix3& Y, const Matrix3& P, Matrix3& H) {
    const Matrix3 YP = timesTransposed(Y, P);
    H += 0.5 * (YP + YP.transpose());
    H.diagonal().array() -=
        Y.col(0).dot(P.col(0)) + Y.col(1).dot(P.col(1)) + Y.col(2).dot(P.col(2));
  }

  // Phi'' (lambda frozen; see the file comment) but the second derivatives of e1 and gamma
  // themselves, P and Q the two nodes' weights.
  static void addTwiceSineCurvature(const Geometry& g, const Matrix3& P, const Matrix3& Q,
                                    FrameHessian& F) {
    addFrameCurvature(g, P + Q, F);     // <e_i''; p_i>
    addNodeCoupling(g, P, F.ea, F.ga);  // e'^T p' + p'^T e'
    addNodeCoupling(g, Q, F.eb, F.gb);
    addNodalAxesCurvature(g.E, P, F.aa);  // <p_i''; e_i>
    addNodalAxesCurvature(g.E, Q, F.bb);
  }

  // The symmetric Hessian over [c, alpha, beta] in 3x3 blocks; those below the diagonal are the
  // transposes of these.
  struct Hessian {
    Matrix3 cc, ca, cb, aa, ab, bb;
  };

  // H = B^T F B for [de1; dgamma; dalpha; dbeta] = B [dc; dalpha; dbeta]: de1 = A dc and
  // dgamma = G_alpha dalpha + G_beta dbeta with G_alpha = (I + W)/2, G_beta = (I - W)/2, W = ~w
  // (so G_alpha^T = G_beta). So H_ca = A (F_eg G_alpha + F_ea), and e.g.
  // H_aa = G_alpha^T F_gg G_alpha + G_alpha^T F_ga + F_ga^T G_alpha + F_aa, where with K = F_gg W
  // and W F_gg = -K^T (F_gg is symmetric) G_alpha^T F_gg G_alpha = (F_gg + K + K^T - W K)/4 and
  // G_alpha^T F_ga + F_ga^T G_alpha = sym(F_ga - W F_ga).
  static Hessian chainRule(const Geometry& g, const FrameHessian& F) {
    const Vector3& w = g.w;
    Hessian H;
    H.cc = chordProjectionColumns(g, chordProjectionColumns(g, F.ee).transpose());  // A ee A
    const Matrix3 egW = crossRows(F.eg, w);
    H.ca = chordProjectionColumns(g, 0.5 * (F.eg + egW) + F.ea);
    H.cb = chordProjectionColumns(g, 0.5 * (F.eg - egW) + F.eb);
    const Matrix3 K = crossRows(F.gg, w), WK = crossColumns(w, K);
    const Matrix3 Wga = crossColumns(w, F.ga), Wgb = crossColumns(w, F.gb);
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
  static void addChordTerms(const Geometry& g, const S& axialStiffness, const S& axialForce,
                            const Vector3& p, Hessian& H) {
    const Vector3 e1 = g.E.col(0);
    const S pe = p.dot(e1) / g.lengthSquared, nl = axialForce / g.length;
    const Vector3 q = p / g.lengthSquared;
    H.cc.noalias() += ((axialStiffness - nl + 3.0 * pe) * e1 - q) * e1.transpose();
    H.cc.noalias() -= e1 * q.transpose();
    H.cc.diagonal().array() += nl - pe;
  }

  // d2(m . gamma2) over (alpha, beta), m the weight on dgamma (the gradient's onGamma):
  // m . gamma2 = delta^T Am sigma + delta^T Bm delta with Am = (w m^T - (m.w) I)/8 and
  // Bm = w (w x m)^T / 8 (setMeanRotation); alpha = (sigma - delta)/2, beta = (sigma + delta)/2
  // gives the blocks.
  static void addMeanRotationSecondOrder(const Geometry& g, const Vector3& m, Hessian& H) {
    const Vector3 w8 = g.w / 8.0, wxm = g.w.cross(m);
    Matrix3 Am = w8 * m.transpose();
    Am.diagonal().array() -= m.dot(w8);
    Matrix3 B = w8 * wxm.transpose();
    B += B.transpose().eval();
    const Matrix3 Aa = Am + Am.transpose(), Ad = Am.transpose() - Am;
    H.aa += B - Aa;
    H.bb += B + Aa;
    H.ab += Ad - B;
  }

  // The tangent in [u1 w1 u2 w2] from H over [c, alpha, beta]: the chord block enters with the
  // signs of c = u2 - u1.
  static void scatterTangent(const Hessian& H, Eigen::Matrix<S, 12, 12, Eigen::RowMajor>& t) {
    t.template block<3, 3>(0, 0) = H.cc;
    t.template block<3, 3>(0, 6) = -H.cc;
    t.template block<3, 3>(6, 0) = -H.cc;
    t.template block<3, 3>(6, 6) = H.cc;
    t.template block<3, 3>(0, 3) = -H.ca;
    t.template block<3, 3>(6, 3) = H.ca;
    t.template block<3, 3>(3, 0) = -H.ca.transpose();
    t.template block<3, 3>(3, 6) = H.ca.transpose();
    t.template block<3, 3>(0, 9) = -H.cb;
    t.template block<3, 3>(6, 9) = H.cb;
    t.template block<3, 3>(9, 0) = -H.cb.transpose();
    t.template block<3, 3>(9, 6) = H.cb.transpose();
    t.template block<3, 3>(3, 3) = H.aa;
    t.template block<3, 3>(3, 9) = H.ab;
    t.template block<3, 3>(9, 3) = H.ab.transpose();
    t.template block<3, 3>(9, 9) = H.bb;
  }

  // Local DOF (3) of geometry g and their forces; u_l = L - L0 written so that small elongations
  // keep their digits. Returns the rotational DOF with (for the forces) their first and second
  // derivatives with respect to the twice-sines, node 1 then 2.
  template <Use use>
  [[gnu::noinline]] static LocalRotations setSection(const Geometry& g, const S& restLength,
                                                     const Stiffness& k, Section& out) {
    Array6 twiceSine;
    twiceSine.template head<3>() = twiceSines(g.E, g.T).array();
    twiceSine.template tail<3>() = twiceSines(g.E, g.U).array();
    const LocalRotations d = localRotations<use>(twiceSine);
    out.localDeformation.template head<3>() = d.value.template head<3>();
    out.localDeformation.template tail<3>() = d.value.template tail<3>();
    out.localDeformation[3] =
        (g.lengthSquared - restLength * restLength) / (g.length + restLength);
    out.localForce = localStiffnessTimes(k, restLength, out.localDeformation);
    out.frame = g.E;
    out.length = g.length;
    return d;
  }

  static Section section(const Nodes& nodes, const S& restLength, const Stiffness& k) {
    Section out;
    setSection<Use::section>(elementGeometry<Use::section>(nodes), restLength, k, out);
    return out;
  }

  static void evaluate(const Nodes& nodes, const S& restLength, const Stiffness& k,
                       bool wantTangent, Response& out) {
    const Geometry g = elementGeometry<Use::forces>(nodes);
    const LocalRotations d = setSection<Use::forces>(g, restLength, k, out);
    const S* first = d.first.data();

    // F = gradient of Phi + N L, lambda = d' f, N = f_axial; mapped to the twelve nodal DOF
    // [u1 w1 u2 w2] (the chord change is u2 - u1).
    S force[6];
    for (int j = 0; j < 6; ++j) force[j] = out.localForce[kLocalIndex[j]];
    const Matrix3 P =
        weightedAxes(g.T, Vector3(first[0] * force[0], first[1] * force[1], first[2] * force[2]));
    const Matrix3 Q =
        weightedAxes(g.U, Vector3(first[3] * force[3], first[4] * force[4], first[5] * force[5]));
    const FrameGradient f = weightedFrameGradient(g, P + Q);
    const S axialForce = out.localForce[3];
    Vector9 gradient = toVariables(g, f, weightsMoment(g.E, P), weightsMoment(g.E, Q));
    gradient.template head<3>() += axialForce * g.E.col(0);
    out.force.template head<3>() = -gradient.template head<3>();
    out.force.template segment<3>(3) = gradient.template segment<3>(3);
    out.force.template segment<3>(6) = gradient.template head<3>();
    out.force.template tail<3>() = gradient.template tail<3>();
    if (!wantTangent) return;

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
    // Spins do not commute: the moment at the spun triad exp(~b) T, differentiated with respect to
    // b, picks up -1/2 ~m besides the Hessian (from exp(~a) exp(~b) = exp(~(a + b + a x b / 2 +
    // ...))). This is what makes the corotational tangent non-symmetric away from equilibrium.
    addCrossMatrix(-0.5 * out.force.template segment<3>(3), out.tangent.template block<3, 3>(3, 3));
    addCrossMatrix(-0.5 * out.force.template segment<3>(9), out.tangent.template block<3, 3>(9, 9));
  }
};

// Lane l of a matrix of lanes into field(out[l]) for the first count elements.
template <typename Packed, typename Out, typename Field>
void unpack(const Packed& lanes, int count, Out* out, Field field) {
  double* to[Lanes::kCount];
  for (int l = 0; l < count; ++l) to[l] = field(out[l]).data();
  unpackLanes(lanes.data(), static_cast<int>(lanes.size()), count, to);
}

// Element l into lane l; the lanes from count on repeat the first element.
struct PackedElements {
  ElementNodesOf<Lanes> nodes;
  BeamStiffnessOf<Lanes> stiffness;
  Lanes restLength;
  PackedElements(int count, const ElementNodes* x, const double* length, const BeamStiffness* k) {
    if (count < 1 || count > kElementLanes)
      throw std::invalid_argument("corotational element: 1 to 8 elements at once");
    static_assert(Lanes::kCount == kElementLanes);
    for (int l = 0; l < Lanes::kCount; ++l) {
      const int e = l < count ? l : 0;
      for (int i = 0; i < 3; ++i) {
        nodes.x1[i].set(l, x[e].x1[i]);
        nodes.x2[i].set(l, x[e].x2[i]);
      }
      for (int i = 0; i < 4; ++i) {
        nodes.q1.coeffs()[i].set(l, x[e].q1.coeffs()[i]);
        nodes.q2.coeffs()[i].set(l, x[e].q2.coeffs()[i]);
      }
      stiffness.EA.set(l, k[e].EA);
      stiffness.EI.set(l, k[e].EI);
      stiffness.GJ.set(l, k[e].GJ);
      restLength.set(l, length[e]);
    }
  }
};

template <typename Out>
void unpackSection(const CorotationalSectionOf<Lanes>& r, int count, Out* out) {
  unpack(r.localDeformation, count, out, [](Out& o) -> auto& { return o.localDeformation; });
  unpack(r.localForce, count, out, [](Out& o) -> auto& { return o.localForce; });
  unpack(r.frame, count, out, [](Out& o) -> auto& { return o.frame; });
  for (int l = 0; l < count; ++l) out[l].length = r.length[l];
}

}  // namespace

CorotationalSection evaluateCorotationalSection(const ElementNodes& nodes, double restLength,
                                                const BeamStiffness& k) {
  return Kernel<double>::section(nodes, restLength, k);
}

CorotationalResponse evaluateCorotationalElement(const ElementNodes& nodes, double restLength,
                                                 const BeamStiffness& k, bool wantTangent) {
  CorotationalResponse out;
  Kernel<double>::evaluate(nodes, restLength, k, wantTangent, out);
  return out;
}

void evaluateCorotationalElements(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, bool wantTangent,
                                  CorotationalResponseOf<Lanes>& out) {
  const PackedElements in(count, nodes, restLength, stiffness);
  Kernel<Lanes>::evaluate(in.nodes, in.restLength, in.stiffness, wantTangent, out);
}

void evaluateCorotationalElements(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, bool wantTangent,
                                  CorotationalResponse* out) {
  CorotationalResponseOf<Lanes> r;
  evaluateCorotationalElements(count, nodes, restLength, stiffness, wantTangent, r);
  unpackSection(r, count, out);
  using Out = CorotationalResponse;
  unpack(r.force, count, out, [](Out& o) -> auto& { return o.force; });
  if (wantTangent) unpack(r.tangent, count, out, [](Out& o) -> auto& { return o.tangent; });
}

void evaluateCorotationalSections(int count, const ElementNodes* nodes, const double* restLength,
                                  const BeamStiffness* stiffness, CorotationalSection* out) {
  const PackedElements in(count, nodes, restLength, stiffness);
  unpackSection(Kernel<Lanes>::section(in.nodes, in.restLength, in.stiffness), count, out);
}

}  // namespace pipelay
