#include "sim/potential.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "sim/huge_pages.hpp"

namespace impulse {

Potential::Potential(std::vector<const Energy*> terms, int vertex_count)
    : terms_(std::move(terms)), vertex_count_(vertex_count) {
  size_t nv = 0, ng = 0, nh = 0;
  for (const Energy* e : terms_) {
    const size_t d = 3 * e->stencil_size();
    value_offset_.push_back(nv);
    grad_offset_.push_back(ng);
    hess_offset_.push_back(nh);
    nv += e->stencil_count();
    ng += e->stencil_count() * d;
    nh += e->stencil_count() * d * d;
  }
  values_.resize(nv);
  grads_.resize(ng);
  resize_on_huge_pages(&hess_, nh);  // the largest array of a step (sim/huge_pages.hpp)
  set_pinned(std::vector<char>(vertex_count_, 0));
}

void Potential::set_pinned(const std::vector<char>& pinned) {
  pinned_ = pinned;
  free_dof_.assign(vertex_count_, -1);
  free_dofs_ = 0;
  for (int v = 0; v < vertex_count_; ++v)
    if (!pinned_[v]) {
      free_dof_[v] = free_dofs_;
      free_dofs_ += 3;
    }
  build_layout();
}

void Potential::build_layout() {
  struct Entry {
    int col, row;
    int64_t source;
  };
  std::vector<Entry> entries;
  size_t estimate = 0;
  for (const Energy* e : terms_) {
    const size_t d = 3 * e->stencil_size();
    estimate += e->stencil_count() * d * (d + 1) / 2;
  }
  reserve_on_huge_pages(&entries, estimate);
  for (size_t t = 0; t < terms_.size(); ++t) {
    const Energy& e = *terms_[t];
    const int d = 3 * e.stencil_size();
    for (int s = 0; s < e.stencil_count(); ++s) {
      const int* v = e.stencil_vertices(s);
      const int64_t base = hess_offset_[t] + int64_t(s) * d * d;
      for (int b = 0; b < d; ++b) {
        const int fb = free_dof_[v[b / 3]];
        if (fb < 0) continue;
        const int gb = fb + b % 3;
        for (int a = 0; a < d; ++a) {
          const int fa = free_dof_[v[a / 3]];
          if (fa < 0) continue;
          const int ga = fa + a % 3;
          if (ga <= gb) entries.push_back({gb, ga, base + int64_t(b) * d + a});
        }
      }
    }
  }
  tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& p, const Entry& q) {
    if (p.col != q.col) return p.col < q.col;
    if (p.row != q.row) return p.row < q.row;
    return p.source < q.source;
  });

  pattern_ = UpperPattern{};
  pattern_.n = free_dofs_;
  pattern_.col_ptr.assign(free_dofs_ + 1, 0);
  gather_ptr_.clear();
  resize_on_huge_pages(&gather_idx_, entries.size());
  for (size_t k = 0; k < entries.size(); ++k) {
    const bool new_nonzero =
        k == 0 || entries[k].col != entries[k - 1].col || entries[k].row != entries[k - 1].row;
    if (new_nonzero) {
      pattern_.row_idx.push_back(entries[k].row);
      pattern_.col_ptr[entries[k].col + 1]++;
      gather_ptr_.push_back(static_cast<int64_t>(k));
    }
    gather_idx_[k] = entries[k].source;
  }
  gather_ptr_.push_back(static_cast<int64_t>(entries.size()));
  std::partial_sum(pattern_.col_ptr.begin(), pattern_.col_ptr.end(), pattern_.col_ptr.begin());
}

double Potential::value(const Positions& x) {
  for (size_t t = 0; t < terms_.size(); ++t)
    terms_[t]->evaluate_values(x, values_.data() + value_offset_[t]);
  return std::accumulate(values_.begin(), values_.end(), 0.0);
}

void Potential::gradient_and_hessian(const Positions& x, bool project_spd,
                                     Eigen::VectorXd* gradient,
                                     std::vector<double>* hessian_values) {
  for (size_t t = 0; t < terms_.size(); ++t)
    terms_[t]->evaluate_derivatives(x, project_spd, grads_.data() + grad_offset_[t],
                                    hess_.data() + hess_offset_[t]);
  gather_gradient(gradient);
  hessian_values->resize(pattern_.nonzeros());
  double* out = hessian_values->data();
  tbb::parallel_for(0, pattern_.nonzeros(), [&](int k) {
    double sum = 0.0;
    for (int64_t j = gather_ptr_[k]; j < gather_ptr_[k + 1]; ++j) sum += hess_[gather_idx_[j]];
    out[k] = sum;
  });
}

void Potential::gradient(const Positions& x, Eigen::VectorXd* gradient) {
  for (size_t t = 0; t < terms_.size(); ++t)
    terms_[t]->evaluate_derivatives(x, false, grads_.data() + grad_offset_[t], nullptr);
  gather_gradient(gradient);
}

double Potential::value_noise(const Positions& x, double phi) const {
  double g1 = 0.0;
  for (double g : grads_) g1 += std::abs(g);
  const double eps = std::numeric_limits<double>::epsilon();
  return 4.0 * eps * (std::abs(phi) + x.cwiseAbs().maxCoeff() * g1);
}

void Potential::gather_gradient(Eigen::VectorXd* gradient) const {
  gradient->setZero(free_dofs_);
  for (size_t t = 0; t < terms_.size(); ++t) {
    const Energy& e = *terms_[t];
    const int d = 3 * e.stencil_size();
    const double* g = grads_.data() + grad_offset_[t];
    for (int s = 0; s < e.stencil_count(); ++s) {
      const int* v = e.stencil_vertices(s);
      for (int a = 0; a < d; ++a) {
        const int f = free_dof_[v[a / 3]];
        if (f >= 0) (*gradient)[f + a % 3] += g[size_t(s) * d + a];
      }
    }
  }
}

void Potential::apply_step(const Positions& x0, const Eigen::VectorXd& dx, double alpha,
                           Positions* x) const {
  *x = x0;
  for (int v = 0; v < vertex_count_; ++v) {
    const int f = free_dof_[v];
    if (f >= 0) x->row(v) += alpha * dx.segment<3>(f).transpose();
  }
}

void Potential::mark_inverted(const Positions& x, std::vector<std::vector<char>>* marks) const {
  marks->resize(terms_.size());
  for (size_t t = 0; t < terms_.size(); ++t) terms_[t]->mark_inverted(x, &(*marks)[t]);
}

int Potential::newly_inverted(const Positions& x,
                              const std::vector<std::vector<char>>& reference) {
  inverted_scratch_.resize(terms_.size());
  int count = 0;
  for (size_t t = 0; t < terms_.size(); ++t) {
    terms_[t]->mark_inverted(x, &inverted_scratch_[t]);
    for (size_t s = 0; s < inverted_scratch_[t].size(); ++s)
      count += inverted_scratch_[t][s] && !reference[t][s];
  }
  return count;
}

bool Potential::steps_into_inversion(const Positions& x,
                                     const std::vector<std::vector<char>>& reference) {
  for (const auto& term : reference)
    for (char inverted : term)
      if (inverted) return false;  // a tangled start: no guard
  return newly_inverted(x, reference) > 0;
}

}  // namespace impulse
