#pragma once
// The stabiliser of HPM: a penalty on the non-affine part of each particle's neighbourhood,
//   E_st = sum_i 1/2 sum_j w_ij R_ij^T P_ij R_ij,   R_ij = u_j - u_i - H_i r0_ij,
// which vanishes for affine motion and suppresses the zero-energy (odd-even) modes of the
// least-squares gradient. Two choices of the 2x2 pair matrices P_ij:
//
//  - kondo: P_ij = C_i I with C_i = d V_i E_hat / tr(A_i) (Kondo et al. 2010; the paper's
//    artificial force, E_hat = 0.5 E by default). It also cancels most of the S wave's O(h^2)
//    dispersion, but not the P wave's (-0.44 % at 18.5 points per S wavelength).
//  - dispersion_free: P_ij = s_i (kL n n^T + kT t t^T), n = r0_ij / |r0_ij|, t its normal,
//    s_i = mu_i V_i / h^2 (times tr(A_lattice) / tr(A_i) where the stencil is truncated), with
//    one pair (kL, kT) for the axis neighbours and one for the diagonal ones. The four numbers
//    are chosen so that the O(h^2) term of the lattice's dispersion relation vanishes for P and
//    S waves in every direction: the bulk operator is fourth order in phase velocity (0.002 %
//    at 18.5, 0.09 % at 10 points per S wavelength, against Kondo's 0.13 % / 0.44 % and
//    0.47 % / 1.5 %). They depend on lambda/mu linearly: k = k0 + (lambda/mu) k1.
//
// The dispersion condition: a plane wave u = a exp(i k.x) on the lattice has the stiffness
// K(k) = V C(k, k) + K4(k) + O(k^6) with the LS gradient's cubic error
//   K4_el = -(V/6) sum_cd D_ac,bd (k_c S_d + S_c k_d),  S = sum_j (k.r_j)^3 g_j,
// and the stabiliser's  K4_st = (1/4) sum_j w_j (k.r_j)^4 P_j.  a^T K4 a = 0 for a = k/|k|
// (P) and a = k_perp/|k| (S) at three directions is a linear system for (kL, kT) of both
// shells; it is consistent (the lattice's quartic symmetry), solved by least squares, and the
// residual is checked.
#include "core/weights.hpp"

namespace hpmseis::solver {

enum class Stabiliser {
  kondo,            ///< P = C_i I, C_i = d V_i E_hat / tr(A_i) (the paper's artificial force)
  dispersion_free,  ///< longitudinal/transverse pair matrices that cancel the O(h^2) dispersion
};

inline const char* stabiliser_name(Stabiliser s) {
  return s == Stabiliser::kondo ? "kondo" : "dispersion_free";
}

/// (kL, kT) of the axis and the diagonal neighbours, in units of mu V / h^2.
struct PairStiffness {
  double axis_l = 0, axis_t = 0, diag_l = 0, diag_t = 0;
};

/// Coefficients of the dispersion-free stabiliser for the lattice stencil (weight, r_e in h,
/// which must lie in (sqrt 2, 2): the 8-neighbour stencil) as k0 + (lambda/mu) k1: `at_zero`
/// receives k0, `per_lambda` k1. Throws InputError for a radius outside that range and
/// std::logic_error when the linear system has no exact solution (a stencil without the
/// lattice's symmetry).
void dispersion_free_coefficients(WeightFunction weight, double radius_over_h,
                                  PairStiffness& at_zero, PairStiffness& per_lambda);

/// The coefficients for one material: k0 + (lambda/mu) k1.
PairStiffness dispersion_free_coefficients(WeightFunction weight, double radius_over_h,
                                           double lambda_over_mu);

}  // namespace hpmseis::solver
