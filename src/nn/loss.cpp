// The triplet losses of docs/method.md §5 and their gradients.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel {

bool LossOptions::IsValid(std::string* why) const {
  if (type != Type::kPaperHinge && type != Type::kSoftmaxRatio) {
    if (why != nullptr) *why = "unknown loss type";
    return false;
  }
  if (triplets != Triplets::kGiven && triplets != Triplets::kAllInBatch) {
    if (why != nullptr) *why = "unknown triplet selection";
    return false;
  }
  if (!(std::isfinite(margin) && margin > 0)) {
    if (why != nullptr) *why = "loss margin must be finite and > 0";
    return false;
  }
  return true;
}

namespace {

// C(d+, d-) and its partial derivatives for one triplet.
struct TripletCost {
  double c, dc_ddp, dc_ddn;
};

TripletCost triplet_cost(const LossOptions& o, double dp, double dn) {
  if (o.type == LossOptions::Type::kPaperHinge) {
    // eq. (4): C = 1/2 d+^2 + 1/2 max(0, m - d-)^2
    const double h = std::max(0.0, o.margin - dn);
    return {0.5 * dp * dp + 0.5 * h * h, dp, -h};
  }
  // (p+, p-) = softmax(d+, d-); s = p+ - p- + 1; C = s^2.
  // dp+/dd+ = p+ p-, dp+/dd- = -p+ p-, and p- = 1 - p+, so
  // ds/dd+ = 2 p+ p- = -ds/dd-.
  const double mx = std::max(dp, dn);
  const double ep = std::exp(dp - mx), en = std::exp(dn - mx);
  const double pp = ep / (ep + en), pn = en / (ep + en);
  const double s = pp - pn + 1;
  const double g = 2 * s * 2 * pp * pn;
  return {s * s, g, -g};
}

template <typename S>
TripletStats triplet_loss_impl(const LossOptions& o, const Eigen::Matrix<S, -1, -1>& e,
                               Eigen::Matrix<S, -1, -1>* grad) {
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError(why);
  if (o.triplets != LossOptions::Triplets::kGiven) {
    throw OptionsError("the batch-all triplet loss needs the columns' labels");
  }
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
    const auto [c, dc_ddp, dc_ddn] = triplet_cost(o, dp, dn);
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

// Batch all: the distances of every pair of columns once, every valid
// (a, p, n) through them; dC/dd accumulates per pair and reaches the
// embeddings as dd_ij/de_i = (e_i - e_j) / d_ij.
template <typename S>
TripletStats batch_all_loss_impl(const LossOptions& o, const Eigen::Matrix<S, -1, -1>& e,
                                 const std::vector<int>& labels, Eigen::Matrix<S, -1, -1>* grad) {
  const Eigen::Index n = e.cols();
  if (static_cast<Eigen::Index>(labels.size()) != n) {
    throw DataError("batch-all triplet loss: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(n) + " embedding columns");
  }
  Eigen::MatrixXd d(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      d(i, j) = static_cast<double>((e.col(i) - e.col(j)).norm());
    }
  }
  Eigen::MatrixXd dc_dd = Eigen::MatrixXd::Zero(n, n);  // dC/dd(a, x), summed
  TripletStats st;
  double count = 0;
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index p = 0; p < n; ++p) {
      if (p == a || labels[static_cast<std::size_t>(p)] != labels[static_cast<std::size_t>(a)]) continue;
      for (Eigen::Index m = 0; m < n; ++m) {
        if (labels[static_cast<std::size_t>(m)] == labels[static_cast<std::size_t>(a)]) continue;
        const auto [c, dc_ddp, dc_ddn] = triplet_cost(o, d(a, p), d(a, m));
        st.loss += c;
        st.mean_positive_distance += d(a, p);
        st.mean_negative_distance += d(a, m);
        if (d(a, p) < d(a, m)) st.accuracy += 1;
        dc_dd(a, p) += dc_ddp;
        dc_dd(a, m) += dc_ddn;
        count += 1;
      }
    }
  }
  if (count == 0) {
    throw DataError("batch-all triplet loss: no triplet in the batch (it needs two columns of "
                    "one label and one of another)");
  }
  st.triplets = static_cast<int>(std::min<double>(count, std::numeric_limits<int>::max()));
  st.loss /= count;
  st.mean_positive_distance /= count;
  st.mean_negative_distance /= count;
  st.accuracy /= count;
  if (grad != nullptr) {
    grad->setZero(e.rows(), n);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double g = dc_dd(i, j) / count;
        if (g == 0 || d(i, j) == 0) continue;  // a zero distance has the subgradient 0
        const Eigen::Matrix<S, -1, 1> u = (e.col(i) - e.col(j)) * static_cast<S>(g / d(i, j));
        grad->col(i) += u;
        grad->col(j) -= u;
      }
    }
  }
  return st;
}

template <typename S>
TripletStats labelled_loss(const LossOptions& o, const Eigen::Matrix<S, -1, -1>& e,
                           const std::vector<int>& labels, Eigen::Matrix<S, -1, -1>* grad) {
  std::string why;
  if (!o.IsValid(&why)) throw OptionsError(why);
  if (o.triplets == LossOptions::Triplets::kGiven) return triplet_loss_impl<S>(o, e, grad);
  return batch_all_loss_impl<S>(o, e, labels, grad);
}

}  // namespace

TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXf& embeddings,
                          const std::vector<int>& labels, Eigen::MatrixXf* gradient) {
  return labelled_loss<float>(options, embeddings, labels, gradient);
}
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXd& embeddings,
                          const std::vector<int>& labels, Eigen::MatrixXd* gradient) {
  return labelled_loss<double>(options, embeddings, labels, gradient);
}

TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXf& embeddings,
                          Eigen::MatrixXf* gradient) {
  return triplet_loss_impl<float>(options, embeddings, gradient);
}
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXd& embeddings,
                          Eigen::MatrixXd* gradient) {
  return triplet_loss_impl<double>(options, embeddings, gradient);
}

}  // namespace spatialrel
