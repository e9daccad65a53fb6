// 2-D engine: the forward model and its adjoint as products with the kernel spectrum, which
// is computed once at OpenCV's optimal DFT size of the extended image (image + kernel - 1,
// so the circular products equal the linear ones; periodic data comes from the wrap-around
// extension, not from the DFT's own periodicity).
#include <opencv2/imgproc.hpp>

#include "rl_acceleration.hpp"
#include "rl_boundary.hpp"
#include "rl_engine.hpp"
#include "rl_separable.hpp"
#include "rl_step.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {
namespace {

class DftModel {
 public:
  DftModel(cv::Size image, const cv::Mat& kernel, RlBoundary boundary)
      : h_(image.height), w_(image.width), kh_(kernel.rows), kw_(kernel.cols),
        cy_((kh_ - 1) / 2), cx_((kw_ - 1) / 2), ly_(kh_ - 1 - cy_), lx_(kw_ - 1 - cx_),
        hext_(h_ + kh_ - 1), wext_(w_ + kw_ - 1), boundary_(boundary),
        border_(opencv_border(boundary)) {
    const int mh = cv::getOptimalDFTSize(hext_), mw = cv::getOptimalDFTSize(wext_);
    cv::Mat a;
    cv::flip(kernel, a, -1);  // the forward model as a correlation with the reversed kernel
    cv::Mat padded = cv::Mat::zeros(mh, mw, CV_32F);
    a.copyTo(padded(cv::Rect(0, 0, kw_, kh_)));
    cv::dft(padded, spectrum_, 0, kh_);
    ext_ = cv::Mat::zeros(mh, mw, CV_32F);
    rbuf_ = cv::Mat::zeros(mh, mw, CV_32F);
  }

  // reblurred (h x w) = H u
  void forward(const cv::Mat& u, cv::Mat& reblurred) {
    cv::Mat roi = ext_(cv::Rect(0, 0, wext_, hext_));
    cv::copyMakeBorder(u, roi, ly_, cy_, lx_, cx_, border_, cv::Scalar(0));
    cv::dft(ext_, freq_, 0, hext_);
    cv::mulSpectrums(freq_, spectrum_, freq_, 0, true);
    cv::dft(freq_, out_, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, h_);
    out_(cv::Rect(0, 0, w_, h_)).copyTo(reblurred);
  }

  // ratio = rl_ratio(H u, wdata); to = rl_update(from, H^T ratio, scale).
  void forward_ratio(const cv::Mat& u, const cv::Mat& wdata, const RlPointwise& p,
                     cv::Mat& ratio) {
    forward(u, reblur_);
    ratio.create(h_, w_, CV_32F);
    rl_ratio_vectorised(reblur_.ptr<float>(), wdata.ptr<float>(), h_ * w_, p, ratio.ptr<float>());
  }
  void backward_update(const cv::Mat& ratio, const cv::Mat& from, const float* scale,
                       bool non_negative, cv::Mat& to) {
    backward(ratio, back_);
    rl_update_vectorised(from.ptr<float>(), back_.ptr<float>(), scale, h_ * w_, non_negative,
                         to.ptr<float>());
  }

  // back (h x w) = H^T r
  void backward(const cv::Mat& r, cv::Mat& back) {
    r.copyTo(rbuf_(cv::Rect(0, 0, w_, h_)));  // the rest of rbuf_ stays zero
    cv::dft(rbuf_, freq_, 0, h_);
    cv::mulSpectrums(freq_, spectrum_, freq_, 0, false);
    cv::dft(freq_, out_, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, hext_);
    if (boundary_ == RlBoundary::Zero) {  // scikit-image's 'same' crop (offset c)
      out_(cv::Rect(cx_, cy_, w_, h_)).copyTo(back);
      return;
    }
    fold_2d(out_(cv::Rect(0, 0, wext_, hext_)), ly_, lx_, h_, w_, border_, back, fold_cols_);
  }

 private:
  int h_, w_, kh_, kw_, cy_, cx_, ly_, lx_, hext_, wext_;
  RlBoundary boundary_;
  int border_;
  cv::Mat spectrum_, ext_, rbuf_, freq_, out_, fold_cols_, reblur_, back_;
};

template <class Model>
RlChannelResult iterate(Model& model, RlBoundary boundary, const RlChannelProblem& pb,
                        const RlOptions& o) {
  const RlPointwise p(o);
  const int n = static_cast<int>(pb.observed.total());
  const cv::Size size = pb.observed.size();

  cv::Mat wdata(size, CV_32F), ratio(size, CV_32F), scale;
  rl_weighted_data(pb.observed.ptr<float>(), pb.weights.empty() ? nullptr : pb.weights.ptr<float>(),
                   n, p, wdata.ptr<float>());
  if (!pb.weights.empty() || boundary == RlBoundary::Symmetric) {
    model.backward(pb.weights.empty() ? cv::Mat::ones(size, CV_32F) : pb.weights, scale);
  }
  const float* sp = scale.empty() ? nullptr : scale.ptr<float>();

  cv::Mat x = pb.init.clone(), y(size, CV_32F), xnew(size, CV_32F);
  VectorAcceleration acc(o.accelerate ? n : 0);
  RlChannelResult res;
  auto step = [&](const cv::Mat& from, cv::Mat& to) {
    model.forward_ratio(from, wdata, p, ratio);
    model.backward_update(ratio, from, sp, o.non_negative, to);
  };
  for (int it = 0; it < o.iterations;) {
    if (o.cancelled && o.cancelled()) {
      res.cancelled = true;
      break;
    }
    const cv::Mat* from = &x;
    if (o.accelerate) {
      acc.predict(x.ptr<float>(), y.ptr<float>(), o.non_negative);
      from = &y;
    }
    step(*from, xnew);
    if (o.accelerate) {
      if (acc.lambda() > 0 && !rl_all_finite(xnew.ptr<float>(), n)) {
        ++res.acceleration_fallbacks;
        acc.reset();
        x.copyTo(y);
        step(y, xnew);
      }
      acc.record(x.ptr<float>(), from->ptr<float>(), xnew.ptr<float>());
    }
    const double change = o.stop_relative_change > 0
                              ? rl_relative_change(xnew.ptr<float>(), x.ptr<float>(), n)
                              : 1.0;
    std::swap(x, xnew);
    res.iterations = ++it;
    if (change < o.stop_relative_change) {
      res.converged = true;
      break;
    }
  }
  res.estimate = x;
  return res;
}

}  // namespace

RlChannelResult rl_dft_engine(const RlChannelProblem& pb, const RlOptions& o) {
  const RlBoundary boundary = o.boundary == RlBoundary::Taper ? RlBoundary::Periodic : o.boundary;
  cv::Mat col, row;
  if (o.separable && separate_kernel(pb.kernel, col, row)) {
    SeparableModel model(pb.observed.size(), col, row, boundary);
    RlChannelResult r = iterate(model, boundary, pb, o);
    r.engine = "separable";
    return r;
  }
  DftModel model(pb.observed.size(), pb.kernel, boundary);
  RlChannelResult r = iterate(model, boundary, pb, o);
  r.engine = "dft";
  return r;
}

}  // namespace erfinv_stage
