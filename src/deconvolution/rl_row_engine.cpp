// Row engine: a 1 x k PSF blurs each row on its own, so RL splits into independent row
// problems. Each row runs all its iterations on a few small buffers (a 1936-pixel row is
// ~8 KB per buffer) that stay in L1/L2, instead of streaming the whole image per iteration.
#include <algorithm>
#include <atomic>
#include <memory>
#include <vector>

#include "rl_acceleration.hpp"
#include "rl_boundary.hpp"
#include "rl_engine.hpp"
#include "rl_row_group.hpp"
#include "rl_step.hpp"
#include "lane_correlation.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {
namespace {

// Per-thread state for solving rows one after the other.
class RowSolver {
 public:
  RowSolver(const RowSetup& s, const RlOptions& o)
      : s_(s), o_(o), p_(o), ext_(s.n, s.left, s.c, s.boundary),
        acc_(o.accelerate ? s.n : 0) {
    const int n = s.n, k = s.k;
    ext_buf_.resize(ext_.size());
    reblur_.resize(n);
    ratio_.resize(n);
    padded_.assign(n + 2 * (k - 1), 0.f);
    full_.resize(n + k - 1);
    back_.resize(n);
    wdata_.resize(n);
    scale_.resize(n);
    x_.resize(n);
    y_.resize(n);
    xnew_.resize(n);
    if (s.use_fft) fft_ = std::make_unique<RowFftCorrelator>(n, s.a);
  }

  // Returns the iterations run; `converged`, `cancelled` and `fallbacks` are updated.
  int solve(const float* g, const float* w, const float* init, float* out, bool& converged,
            bool& cancelled, int& fallbacks) {
    const int n = s_.n;
    if (w)
      rl_weighted_data(g, w, n, p_, wdata_.data());
    else
      offset_clamped(g, p_.readout, n, p_.non_negative, wdata_.data());
    const float* scale = nullptr;
    if (s_.need_scale) {
      if (w) {
        backward(w, scale_.data());
      } else {
        std::vector<float> ones(n, 1.f);
        backward(ones.data(), scale_.data());
      }
      scale = scale_.data();
    }
    if (init)
      std::copy(init, init + n, x_.begin());
    else
      std::fill(x_.begin(), x_.end(), s_.init_value);
    if (o_.accelerate) acc_.reset();
    int it = 0;
    converged = false;
    for (; it < o_.iterations;) {
      if (o_.cancelled && o_.cancelled()) {
        cancelled = true;
        break;
      }
      const float* from = x_.data();
      if (o_.accelerate) {
        acc_.predict(x_.data(), y_.data(), o_.non_negative);
        from = y_.data();
      }
      step(from, scale, xnew_.data());
      if (o_.accelerate) {
        if (acc_.lambda() > 0 && !rl_all_finite(xnew_.data(), n)) {
          ++fallbacks;  // extrapolation overshot: plain step from x instead
          acc_.reset();
          std::copy(x_.begin(), x_.end(), y_.begin());
          step(from = y_.data(), scale, xnew_.data());
        }
        acc_.record(x_.data(), from, xnew_.data());
      }
      const double change = o_.stop_relative_change > 0
                                ? rl_relative_change(xnew_.data(), x_.data(), n)
                                : 1.0;
      x_.swap(xnew_);
      ++it;
      if (change < o_.stop_relative_change) {
        converged = true;
        break;
      }
    }
    std::copy(x_.begin(), x_.end(), out);
    return it;
  }

 private:
  // x_new = y * H^T(ratio(H y)) / scale
  void step(const float* y, const float* scale, float* x_new) {
    const int n = s_.n, k = s_.k;
    ext_.extend(y, ext_buf_.data());
    if (!fft_ && s_.boundary == RlBoundary::Zero && p_.damp22 == 0 && !scale) {
      // The common case fused: the ratio goes straight into the zero-padded buffer of the
      // backward correlation, and all three passes are vectorised.
      correlate_valid(ext_buf_.data(), n, s_.a.ptr<float>(0), k, reblur_.data());
      divide_offset(wdata_.data(), reblur_.data(), p_.readout, kRlDivisionEps, n,
                    padded_.data() + (k - 1));
      correlate_valid(padded_.data() + s_.c, n, s_.h.ptr<float>(0), k, back_.data());
      multiply_clamped(y, back_.data(), n, o_.non_negative, x_new);
      return;
    }
    if (fft_)
      fft_->correlate(ext_buf_.data(), reblur_.data());
    else
      correlate_valid(ext_buf_.data(), n, s_.a.ptr<float>(0), k, reblur_.data());
    rl_ratio(reblur_.data(), wdata_.data(), n, p_, ratio_.data());
    backward(ratio_.data(), back_.data());
    rl_update(y, back_.data(), scale, n, o_.non_negative, x_new);
  }

  // out = H^T r: the full correlation of r with the kernel on the extended row, folded back.
  // Zero mode takes scikit-image's crop (offset c), which is the exact adjoint for odd k.
  void backward(const float* r, float* out) {
    const int n = s_.n, k = s_.k;
    const bool zero = s_.boundary == RlBoundary::Zero;
    if (fft_) {
      fft_->convolve_full(r, full_.data());
    } else {
      std::copy(r, r + n, padded_.begin() + (k - 1));  // the zero margins never change
      if (zero) {
        correlate_valid(padded_.data() + s_.c, n, s_.h.ptr<float>(0), k, out);
        return;
      }
      correlate_valid(padded_.data(), n + k - 1, s_.h.ptr<float>(0), k, full_.data());
    }
    if (zero)
      std::copy(full_.begin() + s_.c, full_.begin() + s_.c + n, out);
    else
      ext_.fold(full_.data(), out);
  }

  const RowSetup& s_;
  const RlOptions& o_;
  RlPointwise p_;
  RowExtension ext_;
  VectorAcceleration acc_;
  std::unique_ptr<RowFftCorrelator> fft_;
  std::vector<float> ext_buf_, reblur_, ratio_, padded_, full_, back_, wdata_, scale_, x_, y_,
      xnew_;
};

}  // namespace

RlChannelResult rl_row_engine(const RlChannelProblem& pb, const RlOptions& o) {
  CV_Assert(pb.kernel.rows == 1 && pb.kernel.type() == CV_32FC1);
  RowSetup s;
  s.n = pb.observed.cols;
  s.k = pb.kernel.cols;
  s.c = (s.k - 1) / 2;
  s.left = s.k - 1 - s.c;
  s.init_value = pb.init_value;
  s.boundary = o.boundary == RlBoundary::Taper ? RlBoundary::Periodic : o.boundary;
  // Auto: the plain iteration runs on interleaved rows, whose direct correlation beats the
  // row FFT at every length measured (up to 851 taps on 892-px rows, bench/rl_scaling); the
  // one-row-at-a-time solver (acceleration, stopping rule) hands over at fft_min_taps.
  const bool plain = !o.accelerate && o.stop_relative_change == 0;
  s.use_fft = o.row_convolution == RlRowConvolution::Fft ||
              (o.row_convolution == RlRowConvolution::Auto && !plain && s.k >= o.fft_min_taps);
  // The symmetric model's H^T 1 is not 1 for an asymmetric PSF; the others' is (zero: by
  // scikit-image's definition, which leaves the border fall-off in).
  s.need_scale = !pb.weights.empty() || s.boundary == RlBoundary::Symmetric;
  s.h = pb.kernel.clone();
  cv::flip(pb.kernel, s.a, 1);

  RlChannelResult res;
  res.estimate.create(pb.observed.size(), CV_32FC1);
  res.engine = s.use_fft ? "rows-fft" : "rows-direct";
  std::atomic<int> max_it{0}, fallbacks{0};
  std::atomic<bool> all_converged{true}, cancelled{false};
  const int rows = pb.observed.rows;
  const int threads = std::max(1, cv::getNumThreads());
  auto merge = [&](int local_max, int local_fb, bool local_conv) {
    int cur = max_it.load();
    while (local_max > cur && !max_it.compare_exchange_weak(cur, local_max)) {
    }
    fallbacks += local_fb;
    if (!local_conv) all_converged = false;
  };
  auto row_ptr = [](const cv::Mat& m, int r) { return m.empty() ? nullptr : m.ptr<float>(r); };
  if (group_solvable(s, o)) {
    // kLanes rows per group, interleaved: the vectorised correlation's fast layout.
    const int groups = (rows + kLanes - 1) / kLanes;
    cv::parallel_for_(
        cv::Range(0, groups),
        [&](const cv::Range& range) {
          RowGroupSolver solver(s, o);
          int local_max = 0;
          for (int gi = range.start; gi < range.end && !cancelled; ++gi) {
            const int r0 = gi * kLanes, nr = std::min(kLanes, rows - r0);
            const float* g[kLanes];
            const float* w[kLanes];
            const float* init[kLanes];
            float* out[kLanes];
            for (int r = 0; r < nr; ++r) {
              g[r] = pb.observed.ptr<float>(r0 + r);
              w[r] = row_ptr(pb.weights, r0 + r);
              init[r] = row_ptr(pb.init, r0 + r);
              out[r] = res.estimate.ptr<float>(r0 + r);
            }
            bool stop = false;
            local_max = std::max(local_max, solver.solve(nr, g, w, init, out, stop));
            if (stop) cancelled = true;
          }
          merge(local_max, 0, false);
        },
        std::max(1, std::min(groups, 4 * threads)));
  } else {
    cv::parallel_for_(
        cv::Range(0, rows),
        [&](const cv::Range& range) {
          RowSolver solver(s, o);
          int local_max = 0, local_fb = 0;
          bool local_conv = true;
          for (int r = range.start; r < range.end && !cancelled; ++r) {
            bool conv = false, stop = false;
            const int it = solver.solve(pb.observed.ptr<float>(r), row_ptr(pb.weights, r),
                                        row_ptr(pb.init, r), res.estimate.ptr<float>(r), conv,
                                        stop, local_fb);
            if (stop) cancelled = true;
            local_max = std::max(local_max, it);
            local_conv = local_conv && conv;
          }
          merge(local_max, local_fb, local_conv);
        },
        std::max(1, std::min(rows, 8 * threads)));
  }
  res.iterations = max_it;
  res.acceleration_fallbacks = fallbacks;
  res.cancelled = cancelled;
  res.converged = all_converged && o.stop_relative_change > 0 && !res.cancelled;
  return res;
}

}  // namespace erfinv_stage
