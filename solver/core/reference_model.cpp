#include "solver/core/reference_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace forgetwin::solver {
namespace {

// A uniform cell list over the reference positions, cells of the kernel support size. Built once;
// particles are bucketed by a counting sort, so the order is deterministic.
template <typename S, int Dim>
class CellList {
 public:
  CellList(const std::vector<Vec<S, Dim>>& x, S cell_size) : cell_size_(cell_size) {
    lo_ = x.front();
    Vec<S, Dim> hi = x.front();
    for (const auto& p : x) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    std::size_t cells = 1;
    for (int a = 0; a < Dim; ++a) {
      dims_[a] = static_cast<int>(floor((hi[a] - lo_[a]) / cell_size_)) + 1;
      cells *= static_cast<std::size_t>(dims_[a]);
    }
    begin_.assign(cells + 1, 0);
    std::vector<std::size_t> cell_of(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      cell_of[i] = Flat(CellOf(x[i]));
      ++begin_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
      begin_[c + 1] += begin_[c];
    items_.resize(x.size());
    std::vector<std::size_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i)
      items_[fill[cell_of[i]]++] = static_cast<int>(i);
  }

  // Calls visit(j) for every particle j in the cells within one cell of point y.
  template <typename Visit>
  void ForEachNear(const Vec<S, Dim>& y, Visit&& visit) const {
    const auto c = CellOf(y);
    std::array<int, 3> from{0, 0, 0}, to{0, 0, 0};
    for (int a = 0; a < Dim; ++a) {
      from[a] = std::max(c[a] - 1, 0);
      to[a] = std::min(c[a] + 1, dims_[a] - 1);
      if (from[a] > to[a]) return;  // y is far outside the box
    }
    for (int k = from[2]; k <= to[2]; ++k)
      for (int j = from[1]; j <= to[1]; ++j)
        for (int i = from[0]; i <= to[0]; ++i) {
          const std::size_t f = Flat({i, j, k});
          for (std::size_t q = begin_[f]; q < begin_[f + 1]; ++q)
            visit(items_[q]);
        }
  }

 private:
  std::array<int, 3> CellOf(const Vec<S, Dim>& y) const {
    std::array<int, 3> c{0, 0, 0};
    for (int a = 0; a < Dim; ++a) {
      const S t = floor((y[a] - lo_[a]) / cell_size_);
      // Clamp far-away images to one cell outside the box so that the caller sees "no cells".
      c[a] = static_cast<int>(std::clamp(t, S(-2), S(dims_[a] + 1)));
    }
    return c;
  }
  std::size_t Flat(const std::array<int, 3>& c) const {
    std::size_t f = 0;
    for (int a = Dim - 1; a >= 0; --a) {
      f = f * static_cast<std::size_t>(dims_[a]) + static_cast<std::size_t>(c[a]);
    }
    return f;
  }

  S cell_size_;
  Vec<S, Dim> lo_;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::size_t> begin_;
  std::vector<int> items_;
};

struct RawPair {
  int j;
  int image;  // bit a < Dim set: coordinate a mirrored about 0; bit Dim: z about the top plane
  bool operator<(const RawPair& o) const { return j != o.j ? j < o.j : image < o.image; }
};

template <typename S, int Dim>
Vec<S, Dim> SignOf(int image) {
  Vec<S, Dim> s;
  for (int a = 0; a < Dim; ++a)
    s[a] = (image >> a) & 1 ? S(-1) : S(1);
  if ((image >> Dim) & 1) s[Dim - 1] = S(-1);
  return s;
}

// The image of a point: sign .* x, plus 2 z_top along z for images across the top plane.
template <typename S, int Dim>
Vec<S, Dim> OffsetUnitOf(int image) {
  Vec<S, Dim> o = Vec<S, Dim>::Zero();
  if ((image >> Dim) & 1) o[Dim - 1] = S(2);
  return o;
}

// Image kinds that exist: any subset of the planes through the origin, and the top plane but
// never together with the bottom plane of the same coordinate.
bool ImageAllowed(int image, int mirror_mask, bool top_mirror, int dim) {
  const int top_bit = 1 << dim, z_bit = 1 << (dim - 1);
  if ((image & top_bit) != 0 && (!top_mirror || (image & z_bit) != 0)) return false;
  return (image & ~(mirror_mask | top_bit)) == 0;
}

// Robust inverse of the symmetric correction matrix M (Eq. 13): eigenvalues below 1e-6 of the
// largest are raised to it, so a corner particle with a nearly rank-deficient neighbourhood gets
// a bounded gradient instead of a blow-up. Returns the smallest eigenvalue ratio seen.
//
// Fixed point: Eigen's tridiagonal QR scales its convergence test by 1/epsilon (2^32, outside the
// Q31.32 range), so there the eigen decomposition is the cyclic Jacobi iteration (Golub & Van
// Loan, Matrix Computations, 4th ed., Algorithm 8.5.3), which needs only sqrt and division and
// converges quadratically on these 2x2 and 3x3 matrices.
template <typename S, int Dim>
void SymmetricEigenByJacobi(Mat<S, Dim> a, Vec<S, Dim>& lambda, Mat<S, Dim>& vectors) {
  vectors.setIdentity();
  for (int sweep = 0; sweep < 12; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < Dim; ++p) {
      for (int q = p + 1; q < Dim; ++q) {
        const S apq = a(p, q);
        if (apq == S(0)) continue;
        rotated = true;
        // t = tan of the angle that zeroes a_pq: t^2 + 2 t theta - 1 = 0, theta = diff / (2 a_pq),
        // the smaller root, written without dividing by a_pq (which may be one resolution step).
        const S diff = a(q, q) - a(p, p);
        const S root = sqrt(diff * diff + S(4) * apq * apq);
        const S magnitude = S(2) * abs(apq) / (abs(diff) + root);
        const S t = (diff < S(0)) == (apq < S(0)) ? magnitude : -magnitude;
        const S c = S(1) / sqrt(t * t + S(1)), s = t * c;
        for (int k = 0; k < Dim; ++k) {  // a = a J, vectors = vectors J
          const S akp = a(k, p), akq = a(k, q);
          a(k, p) = c * akp - s * akq;
          a(k, q) = s * akp + c * akq;
          const S vkp = vectors(k, p), vkq = vectors(k, q);
          vectors(k, p) = c * vkp - s * vkq;
          vectors(k, q) = s * vkp + c * vkq;
        }
        for (int k = 0; k < Dim; ++k) {  // a = J^T a
          const S apk = a(p, k), aqk = a(q, k);
          a(p, k) = c * apk - s * aqk;
          a(q, k) = s * apk + c * aqk;
        }
        a(p, q) = a(q, p) = S(0);
      }
    }
    if (!rotated) break;
  }
  lambda = a.diagonal();
}

template <typename S, int Dim>
Mat<S, Dim> RobustInverse(const Mat<S, Dim>& m, S* ratio) {
  Vec<S, Dim> lambda;
  Mat<S, Dim> vectors;
  if constexpr (ScalarTraits<S>::kFixedPoint) {
    SymmetricEigenByJacobi<S, Dim>(m, lambda, vectors);
  } else {
    Eigen::SelfAdjointEigenSolver<Mat<S, Dim>> eig(m);
    lambda = eig.eigenvalues();
    vectors = eig.eigenvectors();
  }
  const S largest = lambda.cwiseAbs().maxCoeff();
  *ratio = lambda.minCoeff() / largest;
  if (*ratio >= S(1e-6)) return m.inverse();
  const S floor = S(1e-6) * largest;
  for (int a = 0; a < Dim; ++a)
    lambda[a] = std::max(lambda[a], floor);
  return vectors * lambda.cwiseInverse().asDiagonal() * vectors.transpose();
}

}  // namespace

template <typename S, int Dim>
ReferenceModel<S, Dim> BuildReferenceModel(const ReferenceParticles<S, Dim>& particles,
                                           const KernelConfig<S>& kernel) {
  if (particles.size() < 2) throw std::invalid_argument("reference model: fewer than 2 particles");
  if (!(particles.spacing > S(0))) {
    throw std::invalid_argument("reference model: lattice spacing must be > 0 m, got " +
                                std::to_string(double(particles.spacing)));
  }
  if (!(kernel.h_over_dx >= S(0.8) && kernel.h_over_dx <= S(3))) {
    throw std::invalid_argument("kernel: h_over_dx = " + std::to_string(double(kernel.h_over_dx)) +
                                " is outside the expected range [0.8, 3]");
  }
  const std::size_t n = particles.size();
  ReferenceModel<S, Dim> m;
  m.geometry = particles.geometry;
  m.kernel = kernel;
  m.spacing = particles.spacing;
  m.smoothing_length = kernel.h_over_dx * particles.spacing;
  m.position = particles.position;
  m.measure = particles.measure;
  m.volume = particles.volume;
  const S h = m.smoothing_length;
  const S support = KernelSupportFactor<S>() * h;

  int mirror_mask = 0;
  for (int a = 0; a < Dim; ++a)
    mirror_mask |= particles.mirror[a] ? (1 << a) : 0;

  // 1. Neighbour pairs, images included, in a deterministic order.
  const CellList<S, Dim> cells(particles.position, support);
  std::vector<std::vector<RawPair>> raw(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<S, Dim>& xi = particles.position[i];
    for (int image = 0; image < (2 << Dim); ++image) {
      if (!ImageAllowed(image, mirror_mask, particles.top_mirror, Dim)) continue;
      const Vec<S, Dim> sign = SignOf<S, Dim>(image);
      // |image(X_j) - X_i| = |X_j - image(X_i)| for a reflection.
      const Vec<S, Dim> y =
          sign.cwiseProduct(xi) + particles.top_plane * OffsetUnitOf<S, Dim>(image);
      cells.ForEachNear(y, [&](int j) {
        if (image == 0 && j == static_cast<int>(i)) return;
        if ((particles.position[static_cast<std::size_t>(j)] - y).norm() < support) {
          raw[i].push_back({j, image});
        }
      });
    }
    std::sort(raw[i].begin(), raw[i].end());
  }

  // 2. CSR layout and the corrected gradients (Eqs. 12-13): raw gradient a_p = m_j |W'| X_ij / R,
  //    M_i = sum_p X_ij (x) a_p, g_p = M_i^-1 a_p, so that sum_p X_ij (x) g_p = I exactly and the
  //    gradient of any linear field is exact, at free surfaces too.
  m.pair_begin.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    m.pair_begin[i + 1] = m.pair_begin[i] + static_cast<std::uint32_t>(raw[i].size());
  }
  const std::size_t np = m.pair_begin[n];
  m.pair_j.resize(np);
  m.pair_sign.resize(np);
  m.pair_offset_unit.resize(np);
  m.pair_dX.resize(np);
  m.pair_g.resize(np);
  m.pair_g_rev.resize(np);
  m.pair_reverse.resize(np);
  m.pair_hourglass_weight.resize(np);
  m.pair_viscosity_weight.resize(np);
  m.gradient_sum.assign(n, Vec<S, Dim>::Zero());
  m.bottom_image_gradient_sum.assign(n, Vec<S, Dim>::Zero());
  m.top_image_gradient_sum.assign(n, Vec<S, Dim>::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    Mat<S, Dim> correction = Mat<S, Dim>::Zero();
    for (std::size_t q = 0; q < raw[i].size(); ++q) {
      const std::size_t p = m.pair_begin[i] + q;
      const auto j = static_cast<std::size_t>(raw[i][q].j);
      m.pair_j[p] = raw[i][q].j;
      m.pair_sign[p] = SignOf<S, Dim>(raw[i][q].image);
      m.pair_offset_unit[p] = OffsetUnitOf<S, Dim>(raw[i][q].image);
      m.has_images = m.has_images || raw[i][q].image != 0;
      m.pair_dX[p] = m.pair_sign[p].cwiseProduct(particles.position[j]) +
                     particles.top_plane * m.pair_offset_unit[p] - particles.position[i];
      const S r = m.pair_dX[p].norm();
      const S dw = -KernelDwDr<S, Dim>(kernel.type, r, h);
      m.pair_g[p] = (particles.measure[j] * dw / r) * m.pair_dX[p];
      correction += m.pair_dX[p] * m.pair_g[p].transpose();
      // Pair weight w_ij = (V0_i m_j + V0_j m_i) / 2: symmetric, so pair forces balance.
      const S w = S(0.5) * (particles.volume[i] * particles.measure[j] +
                            particles.volume[j] * particles.measure[i]);
      m.pair_hourglass_weight[p] = w * KernelW<S, Dim>(kernel.type, r, h) / (r * r);
      m.pair_viscosity_weight[p] = w * dw;
    }
    if (raw[i].size() < static_cast<std::size_t>(Dim)) {
      throw std::invalid_argument("reference model: particle " + std::to_string(i) + " has only " +
                                  std::to_string(raw[i].size()) +
                                  " neighbours; increase h_over_dx");
    }
    S ratio = S(1);
    // correction = sum X (x) a = M; we need g = M^-T a; M is symmetric (a is parallel to X).
    const Mat<S, Dim> inverse = RobustInverse<S, Dim>(correction, &ratio);
    if (ratio < S(1e-6)) ++m.regularised_particles;
    m.worst_conditioning = std::min(m.worst_conditioning, ratio);
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      m.pair_g[p] = inverse * m.pair_g[p];
      m.gradient_sum[i] += m.pair_g[p];
      const int image = raw[i][p - m.pair_begin[i]].image;
      if ((image >> Dim) & 1) m.top_image_gradient_sum[i] += m.pair_g[p];
      if ((image >> (Dim - 1)) & 1) m.bottom_image_gradient_sum[i] += m.pair_g[p];
    }
  }

  // 3. Reverse pairs: (i, j, image) <-> (j, i, image), by binary search in j's sorted list.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      const RawPair key{static_cast<int>(i), raw[i][p - m.pair_begin[i]].image};
      const auto it = std::lower_bound(raw[j].begin(), raw[j].end(), key);
      if (it == raw[j].end() || it->j != key.j || it->image != key.image) {
        throw std::logic_error("reference model: neighbour lists are not symmetric");
      }
      const auto q = m.pair_begin[j] + static_cast<std::uint32_t>(it - raw[j].begin());
      m.pair_g_rev[p] = m.pair_g[q];
      m.pair_reverse[p] = q;
    }
  }
  return m;
}

template ReferenceModel<float, 2> BuildReferenceModel(const ReferenceParticles<float, 2>&,
                                                      const KernelConfig<float>&);
template ReferenceModel<float, 3> BuildReferenceModel(const ReferenceParticles<float, 3>&,
                                                      const KernelConfig<float>&);
template ReferenceModel<double, 2> BuildReferenceModel(const ReferenceParticles<double, 2>&,
                                                       const KernelConfig<double>&);
template ReferenceModel<double, 3> BuildReferenceModel(const ReferenceParticles<double, 3>&,
                                                       const KernelConfig<double>&);
template ReferenceModel<Fixed, 2> BuildReferenceModel(const ReferenceParticles<Fixed, 2>&,
                                                      const KernelConfig<Fixed>&);
template ReferenceModel<Fixed, 3> BuildReferenceModel(const ReferenceParticles<Fixed, 3>&,
                                                      const KernelConfig<Fixed>&);

}  // namespace forgetwin::solver
