// The preconditioner of a solve that follows a certified one (incremental
// solving), without a factorization of its own.
//
// The previous solve proved S + eta I > 0 by factoring its augmented matrix
// K0 = K(eta - lambda) (Lemma 3, certificate.h). Every measurement added since
// adds w |v^H x|^2 to the quadratic form of Eq. (11), one term per residual
// (translation: v^H x = c_j - c_i - z_i t~; rotation: z_j - z_i R~; landmark:
// s_l - c_i - z_i s~), and new poses and landmarks add variables. With U the
// residuals' coefficients on the old variables, B those on the new ones and
// W their weights, the new augmented matrix is
//
//   K+ = [[K0 + U W U^H, U W B^H], [B W U^H, B W B^H + D]],   D = delta on new z,
//
// and K+ [x; x'] = [r; r'] is solved exactly with one solve by K0, the
// Woodbury identity (H = W^-1 + U^H K0^-1 U = W^-1 + F^H F, p x p, with
// K0 = L L^H and F = L^-1 U) and the Schur complement onto the new
// variables (D + residuals among new variables only + B H^-1 B^H, q x q). Its rotation block inverts M+ + diag(d), d = eta - lambda
// on the old poses: the operator of AugmentedPreconditioner with the previous
// solve's shift (preconditioner.h), positive definite because K0 is and the
// new terms are PSD. Setting up costs, per residual touching an old
// variable, a forward solve by L that visits only the elimination-tree paths
// of its few rows, instead of a factorization (measured: streamed
// instructions M3500 -12.9%, intel -4.6%; see UpdateLimits for when a
// factorization is cheaper). Each application is a forward and a backward
// solve by L with the correction in between (so K0^-1 U is never formed).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "augmented_system.h"
#include "cplslam/measurement_graph.h"
#include "preconditioner.h"

namespace cplslam {

// What a certified solve leaves for the next one: its shift eta - lambda
// (S + eta I > 0 was proved), the positive definite factorization of
// K(eta - lambda) that proved it (null if the factor was reused for
// something else afterwards), and the prefix of the graph they describe
// (GraphPrefix).
struct CertifiedFactor : GraphPrefix {
  Eigen::VectorXd shift;
  std::shared_ptr<const AugmentedSystem> system;
  // The solve it describes proved S + eta I > 0 (else the shift is empty).
  bool proved() const { return shift.size() > 0; }
};

// When updating is cheaper than factoring. Each residual touching an old
// variable costs a forward solve along its elimination-tree paths (at most
// nnz(L)) and a sparse column of F in every application, against ~8.6
// instructions per flop of a factorization; the dense Schur complement grows
// as the new variables squared.
struct UpdateLimits {
  // (8 instead of 32: M3500's streamed solves 98.3% updated instead of 99.9%,
  // +0.5% instructions)
  std::size_t max_residuals = 32;
  std::size_t max_new_variables = 64;
  // p nnz(L) must stay below this times the factorization's flops
  // (SolverOptions::preconditioner_update_ratio).
  double max_residual_nonzeros_per_flop = 2;
};

class UpdatedPreconditioner : public Preconditioner {
 public:
  // nullptr when the update exceeds `limits` (a factorization is cheaper
  // then) or `base` does not describe a prefix of `graph`. `delta`
  // regularizes the new rotations.
  static std::unique_ptr<UpdatedPreconditioner> create(const CertifiedFactor& base, const MeasurementGraph& graph,
                                                       double delta, const UpdateLimits& limits = UpdateLimits{});
  Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const override;
  bool shifted() const override { return true; }

  std::size_t num_residuals() const { return static_cast<std::size_t>(f_.cols()); }
  std::size_t num_new_variables() const { return static_cast<std::size_t>(bn_.rows()); }

 private:
  struct Term {  // a residual's coefficient on a row of K0 (permuted order)
    SpIndex row;
    std::complex<double> coeff;
  };
  UpdatedPreconditioner() = default;
  bool setup(const CertifiedFactor& base, const MeasurementGraph& graph, double delta);

  std::shared_ptr<const AugmentedSystem> base_;
  std::size_t old_poses_ = 0, new_poses_ = 0;
  std::vector<std::vector<Term>> old_terms_;  // per residual of U: its terms on K0's rows
  ComplexSparse f_;                           // F = L^-1 U (rows of K0, p columns; etree paths)
  Eigen::MatrixXcd bn_;                       // B (q x p)
  Eigen::LLT<Eigen::MatrixXcd> h_, schur_;
  mutable std::vector<std::complex<double>> w_;  // apply()'s workspace, K0's rows, row by row
};

}  // namespace cplslam
