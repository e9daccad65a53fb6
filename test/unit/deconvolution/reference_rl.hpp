// The test oracle: plain Richardson-Lucy in double precision with direct convolution, written
// from the model in richardson_lucy.hpp (deconvlucy's iteration; scikit-image's zero mode),
// independently of the engines: the adjoint is a scatter, the zero mode's back-projection is
// scikit-image's convolution with the flipped PSF, and the taper is computed from its formula.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {
namespace test {

struct RefImage {
  int h = 0, w = 0;
  std::vector<double> v;
  RefImage() = default;
  RefImage(int h_, int w_, double fill = 0) : h(h_), w(w_), v(static_cast<std::size_t>(h_) * w_, fill) {}
  double& at(int i, int j) { return v[static_cast<std::size_t>(i) * w + j]; }
  double at(int i, int j) const { return v[static_cast<std::size_t>(i) * w + j]; }
};

inline RefImage from_mat(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  RefImage r(d.rows, d.cols);
  for (int i = 0; i < d.rows; ++i)
    for (int j = 0; j < d.cols; ++j) r.at(i, j) = d.at<double>(i, j);
  return r;
}

inline cv::Mat to_mat(const RefImage& r) {
  cv::Mat m(r.h, r.w, CV_64F);
  for (int i = 0; i < r.h; ++i)
    for (int j = 0; j < r.w; ++j) m.at<double>(i, j) = r.at(i, j);
  return m;
}

// Source pixel of extended coordinate i (-1 = zero).
inline int ref_source(int i, int n, RlBoundary b) {
  if (i >= 0 && i < n) return i;
  if (b == RlBoundary::Zero) return -1;
  if (b == RlBoundary::Symmetric) {  // d c b a | a b c d, repeated
    const int period = 2 * n;
    int m = ((i % period) + period) % period;
    return m < n ? m : period - 1 - m;
  }
  return ((i % n) + n) % n;  // periodic / taper
}

struct RefModel {
  RefImage k;
  RlBoundary b;
  int cy, cx;
  // (H u)(i,j) = sum h(r,s) u_ext(i + cy - r, j + cx - s)
  RefImage forward(const RefImage& u) const {
    RefImage y(u.h, u.w);
    for (int i = 0; i < u.h; ++i)
      for (int j = 0; j < u.w; ++j) {
        double s = 0;
        for (int r = 0; r < k.h; ++r)
          for (int c = 0; c < k.w; ++c) {
            const int si = ref_source(i + cy - r, u.h, b), sj = ref_source(j + cx - c, u.w, b);
            if (si >= 0 && sj >= 0) s += k.at(r, c) * u.at(si, sj);
          }
        y.at(i, j) = s;
      }
    return y;
  }
  RefImage backward(const RefImage& q) const {
    RefImage z(q.h, q.w);
    if (b == RlBoundary::Zero) {  // scikit-image: convolve(q, flip(psf), 'same')
      for (int p = 0; p < q.h; ++p)
        for (int t = 0; t < q.w; ++t) {
          double s = 0;
          for (int r = 0; r < k.h; ++r)
            for (int c = 0; c < k.w; ++c) {
              const int i = p + cy - r, j = t + cx - c;
              if (i >= 0 && i < q.h && j >= 0 && j < q.w)
                s += k.at(k.h - 1 - r, k.w - 1 - c) * q.at(i, j);
            }
          z.at(p, t) = s;
        }
      return z;
    }
    for (int i = 0; i < q.h; ++i)  // exact adjoint of forward(): scatter
      for (int j = 0; j < q.w; ++j)
        for (int r = 0; r < k.h; ++r)
          for (int c = 0; c < k.w; ++c) {
            const int si = ref_source(i + cy - r, q.h, b), sj = ref_source(j + cx - c, q.w, b);
            z.at(si, sj) += k.at(r, c) * q.at(i, j);
          }
    return z;
  }
};

inline RefImage ref_edge_taper(const RefImage& g, const RefImage& k) {
  auto weights = [](std::vector<double> p, int n) {
    std::vector<double> a(n, 1.0);
    if (p.size() <= 1) return a;
    const int len = n - 1;
    std::vector<double> z(len, 0.0);
    for (int d = 0; d < len; ++d)
      for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = 0; j < p.size(); ++j)
          if (((static_cast<int>(j) - static_cast<int>(i)) % len + len) % len == d) z[d] += p[i] * p[j];
    const double m = *std::max_element(z.begin(), z.end());
    for (int i = 0; i < len; ++i) a[i] = 1 - z[i] / m;
    a[n - 1] = 1 - z[0] / m;
    return a;
  };
  std::vector<double> pr(k.h, 0), pc(k.w, 0);
  for (int r = 0; r < k.h; ++r)
    for (int c = 0; c < k.w; ++c) pr[r] += k.at(r, c), pc[c] += k.at(r, c);
  const auto ar = weights(pr, g.h), ac = weights(pc, g.w);
  RefModel circ{k, RlBoundary::Periodic, (k.h - 1) / 2, (k.w - 1) / 2};
  const RefImage bl = circ.forward(g);
  const double lo = *std::min_element(g.v.begin(), g.v.end());
  const double hi = *std::max_element(g.v.begin(), g.v.end());
  RefImage out(g.h, g.w);
  for (int i = 0; i < g.h; ++i)
    for (int j = 0; j < g.w; ++j) {
      const double a = ar[i] * ac[j];
      out.at(i, j) = std::clamp(a * g.at(i, j) + (1 - a) * bl.at(i, j), lo, hi);
    }
  return out;
}

// One channel. `weights` may be empty. `per_row_acceleration`: each row is its own problem
// with its own lambda (the row engine, for a 1 x N PSF).
inline cv::Mat reference_rl(const cv::Mat& observed, const cv::Mat& psf, const RlOptions& o,
                            const cv::Mat& weights = cv::Mat(), bool per_row_acceleration = false) {
  RefImage k = from_mat(psf);
  double sum = 0;
  for (double v : k.v) sum += v;
  for (double& v : k.v) v /= sum;
  const RefModel m{k, o.boundary, (k.h - 1) / 2, (k.w - 1) / 2};
  RefImage g = from_mat(observed);
  const bool has_w = !weights.empty();
  RefImage w = has_w ? from_mat(weights) : RefImage(g.h, g.w, 1.0);
  for (std::size_t i = 0; i < g.v.size(); ++i)
    if (w.v[i] == 0) g.v[i] = 0;
  if (o.boundary == RlBoundary::Taper) g = ref_edge_taper(g, k);
  const RefModel mm{k, o.boundary == RlBoundary::Taper ? RlBoundary::Periodic : o.boundary, m.cy, m.cx};

  RefImage wd(g.h, g.w);
  for (std::size_t i = 0; i < g.v.size(); ++i) {
    const double v = w.v[i] * (g.v[i] + o.readout);
    wd.v[i] = o.non_negative ? std::max(v, 0.0) : v;
  }
  const bool scaled = has_w || mm.b == RlBoundary::Symmetric;
  const RefImage scale = scaled ? mm.backward(w) : RefImage();
  RefImage x(g.h, g.w, o.init_value);
  if (o.init == RlInit::Observed) {
    double mean = 0;
    int cnt = 0;
    for (std::size_t i = 0; i < g.v.size(); ++i)
      if (w.v[i] > 0) mean += std::max(g.v[i], 0.0), ++cnt;
    mean /= cnt;
    for (std::size_t i = 0; i < g.v.size(); ++i)
      x.v[i] = w.v[i] > 0 ? (o.non_negative ? std::max(g.v[i], 0.0) : g.v[i]) : mean;
  }
  const double d22 = o.damping * o.damping / 2;
  auto step = [&](const RefImage& y) {
    const RefImage hb = mm.forward(y);
    RefImage q(g.h, g.w);
    for (std::size_t i = 0; i < q.v.size(); ++i) {
      const double yb = hb.v[i] + o.readout + 1e-12;
      double r = wd.v[i] / yb;
      if (d22 > 0) {
        const double dev = (wd.v[i] > 0 ? wd.v[i] * std::log(r) : 0) + yb - wd.v[i];
        const double gg = std::clamp(dev / d22, 0.0, 1.0);
        r = 1 + std::pow(gg, 9) * (10 - 9 * gg) * (r - 1);
      }
      q.v[i] = r;
    }
    const RefImage back = mm.backward(q);
    RefImage out(g.h, g.w);
    for (std::size_t i = 0; i < out.v.size(); ++i) {
      double v = y.v[i] * back.v[i];
      if (scaled) v = scale.v[i] > 1e-6 ? y.v[i] * back.v[i] / scale.v[i] : y.v[i];
      out.v[i] = o.non_negative ? std::max(v, 0.0) : v;
    }
    return out;
  };
  RefImage prev = x, g1, g2;
  int hist = 0;
  for (int it = 0; it < o.iterations; ++it) {
    RefImage y = x;
    if (o.accelerate && hist >= 2) {
      const int groups = per_row_acceleration ? g.h : 1;
      const std::size_t len = x.v.size() / groups;
      for (int grp = 0; grp < groups; ++grp) {
        const std::size_t b = grp * len, e = b + len;
        double num = 0, den = 0;
        for (std::size_t i = b; i < e; ++i) num += g1.v[i] * g2.v[i], den += g2.v[i] * g2.v[i];
        const double l = std::clamp(num / (den + 1e-30), 0.0, 1.0);
        for (std::size_t i = b; i < e; ++i) {
          const double v = x.v[i] + l * (x.v[i] - prev.v[i]);
          y.v[i] = o.non_negative ? std::max(v, 0.0) : v;
        }
      }
    }
    RefImage xn = step(y);
    if (o.accelerate) {
      g2 = g1;
      g1 = RefImage(g.h, g.w);
      for (std::size_t i = 0; i < x.v.size(); ++i) g1.v[i] = xn.v[i] - y.v[i];
      ++hist;
    }
    prev = x;
    x = xn;
  }
  return to_mat(x);
}

}  // namespace test
}  // namespace erfinv_stage
