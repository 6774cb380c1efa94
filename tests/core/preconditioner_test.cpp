// The augmented preconditioner applies (M + diag(d))^-1 exactly (Appendix C),
// also with a caller's leading shift, and falls back to delta when that shift
// makes the augmented matrix indefinite.
#include "preconditioner.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "data_matrix.h"
#include "test_graphs.h"

namespace cplslam {
namespace {

class AugmentedPreconditionerTest : public ::testing::Test {
 protected:
  AugmentedPreconditionerTest()
      : graph_(testing::square_loops(8, 2, 0.05, 0.02, true).graph),
        problem_(build_problem_matrices(graph_)),
        m_(problem_),
        n_(static_cast<Eigen::Index>(graph_.num_poses())),
        g_(Eigen::MatrixXcd::Random(n_, 2)) {}
  MeasurementGraph graph_;
  ProblemMatrices problem_;
  DataMatrix m_;
  Eigen::Index n_;
  Eigen::MatrixXcd g_;
};

TEST_F(AugmentedPreconditionerTest, InvertsMPlusDelta) {
  AugmentedSystem system(problem_);
  AugmentedPreconditioner p(problem_, system);
  EXPECT_FALSE(p.shifted());
  const Eigen::MatrixXcd md = m_.dense() + preconditioner_regularization(problem_) *
                                                    Eigen::MatrixXcd::Identity(n_, n_);
  EXPECT_LT((md * p.apply(g_) - g_).norm(), 1e-8 * g_.norm());
}

TEST_F(AugmentedPreconditionerTest, LeadingShiftMovesTheFirstRotationsOnly) {
  // A positive shift on the first half of the poses keeps K definite.
  const Eigen::Index lead = n_ / 2;
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(lead, 0.5);
  AugmentedSystem system(problem_);
  AugmentedPreconditioner p(problem_, system, &shift);
  EXPECT_TRUE(p.shifted());
  Eigen::VectorXd d = Eigen::VectorXd::Constant(n_, preconditioner_regularization(problem_));
  d.head(lead) = shift;
  const Eigen::MatrixXcd md = m_.dense() + Eigen::MatrixXcd(d.cast<std::complex<double>>().asDiagonal());
  EXPECT_LT((md * p.apply(g_) - g_).norm(), 1e-8 * g_.norm());
}

TEST_F(AugmentedPreconditionerTest, IndefiniteLeadingShiftFallsBackToDelta) {
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(n_, -1e6 * problem_.scale);
  AugmentedSystem system(problem_);
  AugmentedPreconditioner p(problem_, system, &shift);
  EXPECT_FALSE(p.shifted());
  const Eigen::MatrixXcd md = m_.dense() + preconditioner_regularization(problem_) *
                                                    Eigen::MatrixXcd::Identity(n_, n_);
  EXPECT_LT((md * p.apply(g_) - g_).norm(), 1e-8 * g_.norm());
}

}  // namespace
}  // namespace cplslam
