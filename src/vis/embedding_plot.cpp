#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/visualize.hpp"

namespace spatialrel {

void write_embedding_plot_png(const std::string& path, const Eigen::MatrixXf& embeddings,
                              const std::vector<int>& labels,
                              const std::vector<std::string>& label_names,
                              const std::string& title) {
  const Eigen::Index n = embeddings.cols();
  if (n < 2 || static_cast<std::size_t>(n) != labels.size()) {
    throw OptionsError("embedding plot: need at least two embeddings with one label each");
  }
  // The two principal components of the embeddings.
  const Eigen::MatrixXd x = embeddings.cast<double>();
  const Eigen::VectorXd mean = x.rowwise().mean();
  const Eigen::MatrixXd centred = x.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(centred * centred.transpose());
  const Eigen::Index d = x.rows();
  Eigen::MatrixXd basis(d, 2);
  basis.col(0) = es.eigenvectors().col(d - 1);
  basis.col(1).setZero();
  if (d > 1) basis.col(1) = es.eigenvectors().col(d - 2);
  const Eigen::MatrixXd p = basis.transpose() * centred;  // 2 x n

  const int size = 640, margin = 40, legend = 190;
  cv::Mat canvas(size, size + legend, CV_8UC3, cv::Scalar(255, 255, 255));
  const double x0 = p.row(0).minCoeff(), x1 = p.row(0).maxCoeff();
  const double y0 = p.row(1).minCoeff(), y1 = p.row(1).maxCoeff();
  const double sx = (size - 2 * margin) / std::max(1e-12, x1 - x0);
  const double sy = (size - 2 * margin) / std::max(1e-12, y1 - y0);
  // A qualitative palette (BGR), repeated with hollow markers past 10 labels.
  const cv::Scalar palette[10] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                  {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                  {34, 189, 188}, {207, 190, 23}};
  cv::rectangle(canvas, {margin / 2, margin / 2}, {size - margin / 2, size - margin / 2},
                cv::Scalar(200, 200, 200));
  for (Eigen::Index i = 0; i < n; ++i) {
    const int l = std::max(0, labels[static_cast<std::size_t>(i)]);
    const cv::Point c(static_cast<int>(margin + (p(0, i) - x0) * sx),
                      static_cast<int>(size - margin - (p(1, i) - y0) * sy));
    cv::circle(canvas, c, 5, palette[l % 10], l < 10 ? cv::FILLED : 2, cv::LINE_AA);
  }
  const int num = static_cast<int>(std::max<std::size_t>(
      label_names.size(), static_cast<std::size_t>(*std::max_element(labels.begin(), labels.end()) + 1)));
  for (int l = 0; l < num; ++l) {
    const cv::Point c(size + 12, 50 + 24 * l);
    cv::circle(canvas, c, 6, palette[l % 10], l < 10 ? cv::FILLED : 2, cv::LINE_AA);
    const std::string name = l < static_cast<int>(label_names.size()) ? label_names[static_cast<std::size_t>(l)]
                                                                     : "label " + std::to_string(l);
    cv::putText(canvas, name, {c.x + 14, c.y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  }
  cv::putText(canvas, title.empty() ? "embeddings, first two principal components" : title,
              {margin / 2, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(30, 30, 30), 1,
              cv::LINE_AA);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", canvas, png)) throw IoError(path, "PNG encoding failed");
  core::write_file_atomically(path, std::string(png.begin(), png.end()));
}

}  // namespace spatialrel
