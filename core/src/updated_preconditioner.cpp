#include "updated_preconditioner.h"

#include <cmath>

#include "sparse_assembly.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;

struct Residual {
  double weight;
  struct Coeff {
    bool is_new;
    SpIndex index;  // K0's variable index ([beta, z]) if old, else the new variable's
    Complex value;
  };
  std::vector<Coeff> coeffs;
  bool touches_old() const {
    for (const Coeff& c : coeffs)
      if (!c.is_new) return true;
    return false;
  }
};

// Variables of the grown graph in K0's layout (old) or numbered among the new
// ones: c_k, z_k of new pose k at 2 (k - n0), 2 (k - n0) + 1, then new landmarks.
class VariableMap {
 public:
  VariableMap(const CertifiedFactor& base, const MeasurementGraph& graph)
      : n0_(base.num_poses),
        nl0_(base.num_landmarks),
        nb0_(base.num_poses + base.num_landmarks - 1),
        new_poses_(graph.num_poses() - base.num_poses) {}
  void add_translation(std::size_t k, Complex value, Residual* r) const {
    if (k == 0) return;  // c_0 = 0: the gauge
    if (k < n0_) r->coeffs.push_back({false, static_cast<SpIndex>(nl0_ + k - 1), value});
    else r->coeffs.push_back({true, static_cast<SpIndex>(2 * (k - n0_)), value});
  }
  void add_rotation(std::size_t k, Complex value, Residual* r) const {
    if (k < n0_) r->coeffs.push_back({false, static_cast<SpIndex>(nb0_ + k), value});
    else r->coeffs.push_back({true, static_cast<SpIndex>(2 * (k - n0_) + 1), value});
  }
  void add_landmark(std::size_t l, Complex value, Residual* r) const {
    if (l < nl0_) r->coeffs.push_back({false, static_cast<SpIndex>(l), value});
    else r->coeffs.push_back({true, static_cast<SpIndex>(2 * new_poses_ + (l - nl0_)), value});
  }

 private:
  std::size_t n0_, nl0_, nb0_, new_poses_;
};

// The residuals of the measurements added since `base` (v^H x = residual, so
// the coefficients are conjugated: v = e_cj - e_ci - conj(t~) e_zi, ...).
std::vector<Residual> new_residuals(const CertifiedFactor& base, const MeasurementGraph& graph) {
  const VariableMap map(base, graph);
  std::vector<Residual> out;
  const auto& pm = graph.pose_measurements();
  for (std::size_t e = base.num_pose_measurements; e < pm.size(); ++e) {
    const std::size_t i = *graph.pose_index(pm[e].from);
    const std::size_t j = *graph.pose_index(pm[e].to);
    Residual t{pm[e].tau, {}};
    map.add_translation(j, 1.0, &t);
    map.add_translation(i, -1.0, &t);
    map.add_rotation(i, -std::conj(Complex(pm[e].dx, pm[e].dy)), &t);
    out.push_back(std::move(t));
    Residual r{pm[e].kappa, {}};
    map.add_rotation(j, 1.0, &r);
    map.add_rotation(i, -std::conj(std::polar(1.0, pm[e].dtheta)), &r);
    out.push_back(std::move(r));
  }
  const auto& lm = graph.landmark_measurements();
  for (std::size_t e = base.num_landmark_measurements; e < lm.size(); ++e) {
    const std::size_t i = *graph.pose_index(lm[e].pose);
    Residual s{lm[e].nu, {}};
    map.add_landmark(*graph.landmark_index(lm[e].landmark), 1.0, &s);
    map.add_translation(i, -1.0, &s);
    map.add_rotation(i, -std::conj(Complex(lm[e].dx, lm[e].dy)), &s);
    out.push_back(std::move(s));
  }
  return out;
}

bool is_prefix(const CertifiedFactor& base, const MeasurementGraph& graph) {
  // (the sparse forward solves need a simplicial factor)
  return base.system != nullptr && base.system->is_simplicial() && base.is_prefix_of(graph) &&
         base.system->num_poses() == base.num_poses && base.system->num_landmarks() == base.num_landmarks;
}

}  // namespace

std::unique_ptr<UpdatedPreconditioner> UpdatedPreconditioner::create(const CertifiedFactor& base,
                                                                     const MeasurementGraph& graph, double delta,
                                                                     const UpdateLimits& limits) {
  if (!is_prefix(base, graph)) return nullptr;
  const std::size_t new_variables =
      2 * (graph.num_poses() - base.num_poses) + (graph.num_landmarks() - base.num_landmarks);
  if (new_variables > limits.max_new_variables) return nullptr;
  // Residuals touching an old variable: each needs a column of K0^-1 U.
  std::size_t touching = 0;
  const auto& pm = graph.pose_measurements();
  for (std::size_t e = base.num_pose_measurements; e < pm.size(); ++e)
    if (*graph.pose_index(pm[e].from) < base.num_poses || *graph.pose_index(pm[e].to) < base.num_poses) touching += 2;
  const auto& lm = graph.landmark_measurements();
  for (std::size_t e = base.num_landmark_measurements; e < lm.size(); ++e)
    if (*graph.pose_index(lm[e].pose) < base.num_poses || *graph.landmark_index(lm[e].landmark) < base.num_landmarks)
      ++touching;
  if (touching > limits.max_residuals) return nullptr;
  if (static_cast<double>(touching) * base.system->factor_nonzeros() >
      limits.max_residual_nonzeros_per_flop * base.system->factor_flops())
    return nullptr;
  std::unique_ptr<UpdatedPreconditioner> p(new UpdatedPreconditioner());
  if (!p->setup(base, graph, delta)) return nullptr;
  return p;
}

bool UpdatedPreconditioner::setup(const CertifiedFactor& base, const MeasurementGraph& graph, double delta) {
  base_ = base.system;
  old_poses_ = base.num_poses;
  new_poses_ = graph.num_poses() - base.num_poses;
  const Eigen::Index q =
      static_cast<Eigen::Index>(2 * new_poses_ + (graph.num_landmarks() - base.num_landmarks));
  const Eigen::Index size0 = static_cast<Eigen::Index>(base_->size());
  const AugmentedMatrix& k0 = base_->matrix();

  // Split the residuals: U (touching old variables) and those among new ones.
  Eigen::MatrixXcd schur = Eigen::MatrixXcd::Zero(q, q);  // D + B2 W2 B2^H, then + B H^-1 B^H
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(new_poses_); ++k) schur(2 * k + 1, 2 * k + 1) = delta;
  std::vector<Residual> residuals = new_residuals(base, graph);
  std::vector<double> weights;
  std::vector<std::vector<std::pair<SpIndex, Complex>>> new_terms;
  for (const Residual& r : residuals) {
    if (!(r.weight > 0) || !std::isfinite(r.weight)) return false;
    if (!r.touches_old()) {
      for (const auto& a : r.coeffs)
        for (const auto& b : r.coeffs) schur(a.index, b.index) += r.weight * a.value * std::conj(b.value);
      continue;
    }
    weights.push_back(r.weight);
    old_terms_.emplace_back();
    new_terms.emplace_back();
    for (const auto& c : r.coeffs) {
      if (c.is_new) new_terms.back().emplace_back(c.index, c.value);
      else old_terms_.back().push_back({k0.row(static_cast<std::size_t>(c.index)), c.value});
    }
  }
  const Eigen::Index p = static_cast<Eigen::Index>(weights.size());

  // With K0 = L L^H: F = L^-1 U (sparse right-hand sides: only their
  // elimination-tree paths) and H = W^-1 + U^H K0^-1 U = W^-1 + F^H F.
  std::vector<Eigen::Triplet<Complex, SpIndex>> f;
  AugmentedSystem::SparseVector column, path;
  for (Eigen::Index a = 0; a < p; ++a) {
    column.clear();
    for (const Term& t : old_terms_[static_cast<std::size_t>(a)]) column.emplace_back(t.row, t.coeff);
    base_->solve_lower_sparse(column, &path);
    for (const auto& [row, value] : path) f.emplace_back(row, a, value);
  }
  assemble_columns(size0, p, f, &f_);
  if (p > 0) {
    Eigen::MatrixXcd h = Eigen::MatrixXcd(f_.adjoint() * f_);
    for (Eigen::Index a = 0; a < p; ++a) h(a, a) += 1.0 / weights[static_cast<std::size_t>(a)];
    h_.compute(h);
    if (h_.info() != Eigen::Success) return false;
  }

  // Schur complement onto the new variables: D + B2 W2 B2^H + B H^-1 B^H.
  bn_ = Eigen::MatrixXcd::Zero(q, p);
  for (Eigen::Index a = 0; a < p; ++a)
    for (const auto& [index, value] : new_terms[static_cast<std::size_t>(a)]) bn_(index, a) += value;
  if (q > 0) {
    if (p > 0) schur += bn_ * h_.solve(bn_.adjoint());
    schur = 0.5 * (schur + schur.adjoint()).eval();
    schur_.compute(schur);
    if (schur_.info() != Eigen::Success) return false;
  }
  return true;
}

Eigen::MatrixXcd UpdatedPreconditioner::apply(const Eigen::MatrixXcd& g) const {
  // K+ [x; x'] = [r; r'] with r, r' the old and new rotation rows of [0; g].
  // With w = L^-1 r, u = U^H K0^-1 r = F^H w:
  //   x' = Schur^-1 (r' - B H^-1 u),  y = H^-1 (u + B^H x'),
  //   x = K0^-1 (r - U y) = L^-H (w - F y).
  // w is kept row by row (the k columns share each pass over L).
  const Eigen::Index cols = g.cols();
  const AugmentedMatrix& k0 = base_->matrix();
  const std::size_t k = static_cast<std::size_t>(cols);
  w_.assign(base_->size() * k, Complex(0));
  auto w = [&](SpIndex row, Eigen::Index c) -> Complex& { return w_[static_cast<std::size_t>(row) * k + static_cast<std::size_t>(c)]; };
  for (std::size_t pose = 0; pose < old_poses_; ++pose)
    for (Eigen::Index c = 0; c < cols; ++c) w(k0.rotation_row(pose), c) = g(static_cast<Eigen::Index>(pose), c);
  base_->solve_lower_rows(w_.data(), cols);
  const Eigen::Index p = f_.cols();
  const Eigen::Index q = bn_.rows();
  // u = F^H w and w -= F y, F sparse (rows of K0, p columns).
  auto f_adjoint_w = [&] {
    Eigen::MatrixXcd u = Eigen::MatrixXcd::Zero(p, cols);
    for (Eigen::Index a = 0; a < p; ++a)
      for (ComplexSparse::InnerIterator it(f_, a); it; ++it)
        for (Eigen::Index c = 0; c < cols; ++c) u(a, c) += std::conj(it.value()) * w(it.row(), c);
    return u;
  };
  auto subtract_f = [&](const Eigen::MatrixXcd& y) {
    for (Eigen::Index a = 0; a < p; ++a)
      for (ComplexSparse::InnerIterator it(f_, a); it; ++it)
        for (Eigen::Index c = 0; c < cols; ++c) w(it.row(), c) -= it.value() * y(a, c);
  };
  Eigen::MatrixXcd out(g.rows(), cols);
  if (q > 0) {
    Eigen::MatrixXcd x_new = Eigen::MatrixXcd::Zero(q, cols);
    for (std::size_t pose = 0; pose < new_poses_; ++pose)
      x_new.row(static_cast<Eigen::Index>(2 * pose + 1)) = g.row(static_cast<Eigen::Index>(old_poses_ + pose));
    Eigen::MatrixXcd u;
    if (p > 0) {
      u = f_adjoint_w();
      x_new -= bn_ * h_.solve(u);
    }
    x_new = schur_.solve(x_new);
    for (std::size_t pose = 0; pose < new_poses_; ++pose)
      out.row(static_cast<Eigen::Index>(old_poses_ + pose)) = x_new.row(static_cast<Eigen::Index>(2 * pose + 1));
    if (p > 0) subtract_f(h_.solve(u + bn_.adjoint() * x_new));
  } else if (p > 0) {
    subtract_f(h_.solve(f_adjoint_w()));
  }
  base_->solve_lower_adjoint_rows(w_.data(), cols);
  for (std::size_t pose = 0; pose < old_poses_; ++pose)
    for (Eigen::Index c = 0; c < cols; ++c) out(static_cast<Eigen::Index>(pose), c) = w(k0.rotation_row(pose), c);
  return out;
}

}  // namespace cplslam
