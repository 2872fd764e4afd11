// The triplet losses of SPEC section 5 and their gradients.
#include <algorithm>
#include <cmath>
#include <string>

#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel {

bool LossOptions::IsValid(std::string* why) const {
  if (type != Type::kPaperHinge && type != Type::kSoftmaxRatio) {
    if (why != nullptr) *why = "unknown loss type";
    return false;
  }
  if (!(std::isfinite(margin) && margin > 0)) {
    if (why != nullptr) *why = "loss margin must be finite and > 0";
    return false;
  }
  return true;
}

namespace {

template <typename S>
TripletStats triplet_loss_impl(const LossOptions& o, const Eigen::Matrix<S, -1, -1>& e,
                               Eigen::Matrix<S, -1, -1>* grad) {
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError(why);
  if (e.cols() == 0 || e.cols() % 3 != 0) {
    throw DataError("triplet loss needs 3 * T embedding columns, got " + std::to_string(e.cols()));
  }
  const int T = static_cast<int>(e.cols() / 3);
  if (grad != nullptr) grad->setZero(e.rows(), e.cols());
  TripletStats st;
  st.triplets = T;
  for (int t = 0; t < T; ++t) {
    const auto a = e.col(3 * t), p = e.col(3 * t + 1), n = e.col(3 * t + 2);
    const Eigen::Matrix<S, -1, 1> up = a - p, un = a - n;
    const double dp = static_cast<double>(up.norm()), dn = static_cast<double>(un.norm());
    double c, dc_ddp, dc_ddn;
    if (o.type == LossOptions::Type::kPaperHinge) {
      // eq. (4): C = 1/2 d+^2 + 1/2 max(0, m - d-)^2
      const double h = std::max(0.0, o.margin - dn);
      c = 0.5 * dp * dp + 0.5 * h * h;
      dc_ddp = dp;
      dc_ddn = -h;
    } else {
      // (p+, p-) = softmax(d+, d-); s = p+ - p- + 1; C = s^2.
      // dp+/dd+ = p+ p-, dp+/dd- = -p+ p-, and p- = 1 - p+, so
      // ds/dd+ = 2 p+ p- = -ds/dd-.
      const double mx = std::max(dp, dn);
      const double ep = std::exp(dp - mx), en = std::exp(dn - mx);
      const double pp = ep / (ep + en), pn = en / (ep + en);
      const double s = pp - pn + 1;
      c = s * s;
      dc_ddp = 2 * s * 2 * pp * pn;
      dc_ddn = -dc_ddp;
    }
    st.loss += c;
    st.mean_positive_distance += dp;
    st.mean_negative_distance += dn;
    if (dp < dn) st.accuracy += 1;
    if (grad != nullptr) {
      // dd/da = (a - b) / |a - b|; a zero distance has the subgradient 0.
      const Eigen::Matrix<S, -1, 1> gp =
          dp > 0 ? Eigen::Matrix<S, -1, 1>(up * static_cast<S>(dc_ddp / dp / T))
                 : Eigen::Matrix<S, -1, 1>::Zero(e.rows());
      const Eigen::Matrix<S, -1, 1> gn =
          dn > 0 ? Eigen::Matrix<S, -1, 1>(un * static_cast<S>(dc_ddn / dn / T))
                 : Eigen::Matrix<S, -1, 1>::Zero(e.rows());
      grad->col(3 * t) += gp + gn;
      grad->col(3 * t + 1) -= gp;
      grad->col(3 * t + 2) -= gn;
    }
  }
  st.loss /= T;
  st.mean_positive_distance /= T;
  st.mean_negative_distance /= T;
  st.accuracy /= T;
  return st;
}

}  // namespace

TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXf& embeddings,
                          Eigen::MatrixXf* gradient) {
  return triplet_loss_impl<float>(options, embeddings, gradient);
}
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXd& embeddings,
                          Eigen::MatrixXd* gradient) {
  return triplet_loss_impl<double>(options, embeddings, gradient);
}

}  // namespace spatialrel
