// Kalman (Eqns 6.12-6.40, Table 6.1) and LMS (6.41-6.49) identification.
#include "hhc/control/identifier.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hhc::control {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

bool all_finite(const Eigen::VectorXd& v) { return v.allFinite(); }

Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& P) { return 0.5 * (P + P.transpose()); }

}  // namespace

// ----------------------------------------------------------------------------------- Estimate
double Estimate::P11(int j) const { return P.empty() ? 0.0 : P[static_cast<std::size_t>(j)](0, 0); }

Eigen::RowVectorXd Estimate::P12(int j) const {
  if (P.empty()) return Eigen::RowVectorXd::Zero(n());
  return P[static_cast<std::size_t>(j)].block(0, 1, 1, n());
}

Eigen::MatrixXd Estimate::P22(int j) const {
  if (P.empty()) return Eigen::MatrixXd::Zero(n(), n());
  return P[static_cast<std::size_t>(j)].bottomRightCorner(n(), n());
}

Estimate Estimate::known(Model model, const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T) {
  Estimate e;
  e.model = model;
  e.T = T;
  e.Z0 = Z0.size() == 0 ? Eigen::VectorXd::Zero(T.rows()) : Z0;
  require(e.Z0.size() == T.rows(), "Estimate::known: Z0 and T rows differ");
  e.P.assign(static_cast<std::size_t>(T.rows()), Eigen::MatrixXd::Zero(T.cols() + 1, T.cols() + 1));
  return e;
}

const char* to_string(UpdateStatus s) {
  switch (s) {
    case UpdateStatus::kUpdated: return "updated";
    case UpdateStatus::kFirstSample: return "first-sample";
    case UpdateStatus::kNotInformative: return "not-informative";
    case UpdateStatus::kInvalidInput: return "invalid-input";
  }
  return "?";
}

// ------------------------------------------------------------------------------ KalmanNoise
KalmanNoise KalmanNoise::first_study() {
  KalmanNoise k;
  k.V = 0.3e-7;
  k.W0 = k.WT = 0.5e-2;
  k.P0_Z0 = k.P0_T = 0.5e-2;
  return k;
}

KalmanNoise KalmanNoise::scaled(double s) const {
  if (!(s > 0.0) || !std::isfinite(s)) throw std::invalid_argument("KalmanNoise::scaled: the scale must be finite and > 0");
  KalmanNoise n = *this;
  n.V *= s;
  n.W0 *= s;
  n.WT *= s;
  n.P0_Z0 *= s;
  n.P0_T *= s;
  return n;
}

KalmanNoise KalmanNoise::later_study() {
  KalmanNoise k;
  k.V = k.W0 = k.WT = 0.3e-7;
  k.P0_Z0 = k.P0_T = 0.3e-5;
  return k;
}

// ------------------------------------------------------------------------- KalmanIdentifier
KalmanIdentifier::KalmanIdentifier(KalmanCase kalman_case, CovarianceForm form,
                                   const KalmanNoise& noise, const Eigen::VectorXd& Z0_initial,
                                   const Eigen::MatrixXd& T_initial)
    : case_(kalman_case), form_(form) {
  m_ = static_cast<int>(T_initial.rows());
  n_ = static_cast<int>(T_initial.cols());
  require(m_ > 0 && n_ > 0, "KalmanIdentifier: T_initial must be non-empty");
  Z0_known_ = Z0_initial.size() == 0 ? Eigen::VectorXd::Zero(m_) : Z0_initial;
  require(Z0_known_.size() == m_, "KalmanIdentifier: Z0_initial size != rows of T_initial");
  require(T_initial.allFinite() && Z0_known_.allFinite(), "KalmanIdentifier: non-finite initial values");
  T_known_ = T_initial;
  require(noise.V >= 0.0 && noise.W0 >= 0.0 && noise.WT >= 0.0 && noise.P0_Z0 >= 0.0 &&
              noise.P0_T >= 0.0,
          "KalmanIdentifier: noise variances must be >= 0");
  scale_ = noise.row_scale.size() == 0 ? Eigen::VectorXd::Ones(m_) : noise.row_scale;
  require(scale_.size() == m_ && (scale_.array() > 0.0).all() && scale_.allFinite(),
          "KalmanIdentifier: row_scale must have m positive entries");
  R_ = noise.V;

  // Table 6.1: the state x_j of each row and its initial covariance / process noise.
  Eigen::VectorXd p0, q;
  switch (case_) {
    case KalmanCase::kLocalT:
    case KalmanCase::kGlobalT:
      d_ = n_;
      X_ = T_initial;
      p0 = Eigen::VectorXd::Constant(n_, noise.P0_T);
      q = Eigen::VectorXd::Constant(n_, noise.WT);
      break;
    case KalmanCase::kGlobalZ0:
      d_ = 1;
      X_ = Z0_known_;
      p0 = Eigen::VectorXd::Constant(1, noise.P0_Z0);
      q = Eigen::VectorXd::Constant(1, noise.W0);
      break;
    case KalmanCase::kGlobalZ0T:
    default:
      d_ = n_ + 1;
      X_.resize(m_, n_ + 1);
      X_ << Z0_known_, T_initial;
      p0.resize(n_ + 1);
      q.resize(n_ + 1);
      p0 << noise.P0_Z0, Eigen::VectorXd::Constant(n_, noise.P0_T);
      q << noise.W0, Eigen::VectorXd::Constant(n_, noise.WT);
      break;
  }
  Q_ = q.asDiagonal();
  if (form_ == CovarianceForm::kShared) {
    P_.assign(1, Eigen::MatrixXd(p0.asDiagonal()));
  } else {
    P_.resize(static_cast<std::size_t>(m_));
    for (int j = 0; j < m_; ++j) P_[static_cast<std::size_t>(j)] = scale_(j) * p0.asDiagonal().toDenseMatrix();
  }
}

std::string KalmanIdentifier::name() const {
  return "kalman-case" + std::to_string(static_cast<int>(case_)) +
         (form_ == CovarianceForm::kShared ? "-shared" : "-per-row");
}

Eigen::MatrixXd KalmanIdentifier::row_covariance(int j) const {
  require(j >= 0 && j < m_, "KalmanIdentifier::row_covariance: row out of range");
  if (form_ == CovarianceForm::kShared) return scale_(j) * P_[0];
  return P_[static_cast<std::size_t>(j)];
}

UpdateStatus KalmanIdentifier::update(const Eigen::VectorXd& theta, const Eigen::VectorXd& y) {
  require(theta.size() == n_, "KalmanIdentifier::update: theta has wrong size");
  require(y.size() == m_, "KalmanIdentifier::update: y has wrong size");
  if (!all_finite(theta) || !all_finite(y)) return UpdateStatus::kInvalidInput;

  // Observation z (m) and regressor h (d), Table 6.1.
  Eigen::VectorXd h(d_), z(m_);
  switch (case_) {
    case KalmanCase::kLocalT:
      if (!has_previous_) {
        has_previous_ = true;
        theta_prev_ = theta;
        y_prev_ = y;
        return UpdateStatus::kFirstSample;
      }
      h = theta - theta_prev_;  // dtheta
      z = y - y_prev_;          // dy
      theta_prev_ = theta;
      y_prev_ = y;
      break;
    case KalmanCase::kGlobalT:
      h = theta;
      z = y - Z0_known_;
      break;
    case KalmanCase::kGlobalZ0:
      h.setOnes();
      z = y - T_known_ * theta;
      break;
    case KalmanCase::kGlobalZ0T:
      h << 1.0, theta;
      z = y;
      break;
  }

  bool informative = true;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d_, d_);
  // One scalar-measurement Kalman step (6.12-6.18 with phi = I), Joseph form for P:
  //   K = P h / (h'P h + R);  x += K (z - h'x);  P = (I - K h') P (I - K h')' + K R K' + Q.
  auto step = [&](Eigen::MatrixXd& P, double R, const Eigen::MatrixXd& Q, Eigen::VectorXd* K_out) {
    const Eigen::VectorXd Ph = P * h;
    const double s = h.dot(Ph) + R;
    if (!(s > 0.0) || !std::isfinite(s)) {
      informative = false;
      *K_out = Eigen::VectorXd::Zero(d_);
      P = symmetrized(P + Q);
      return;
    }
    const Eigen::VectorXd K = Ph / s;
    const Eigen::MatrixXd A = I - K * h.transpose();
    P = symmetrized(A * P * A.transpose() + (R * K) * K.transpose() + Q);
    *K_out = K;
  };

  if (form_ == CovarianceForm::kShared) {
    // Matrix forms 6.24 / 6.32 / 6.40: X += (z - X h) K'. Row scales cancel in K.
    Eigen::VectorXd K;
    step(P_[0], R_, Q_, &K);
    X_ += (z - X_ * h) * K.transpose();
  } else {
    for (int j = 0; j < m_; ++j) {
      Eigen::VectorXd K;
      step(P_[static_cast<std::size_t>(j)], scale_(j) * R_, scale_(j) * Q_, &K);
      const double innovation = z(j) - X_.row(j).dot(h);
      X_.row(j) += innovation * K.transpose();
    }
  }
  return informative ? UpdateStatus::kUpdated : UpdateStatus::kNotInformative;
}

Estimate KalmanIdentifier::estimate() const {
  Estimate e;
  e.model = case_ == KalmanCase::kLocalT ? Model::kLocal : Model::kGlobal;
  e.P.assign(static_cast<std::size_t>(m_), Eigen::MatrixXd::Zero(n_ + 1, n_ + 1));
  switch (case_) {
    case KalmanCase::kLocalT:
      e.T = X_;
      e.Z0 = Eigen::VectorXd::Zero(m_);
      break;
    case KalmanCase::kGlobalT:
      e.T = X_;
      e.Z0 = Z0_known_;
      break;
    case KalmanCase::kGlobalZ0:
      e.T = T_known_;
      e.Z0 = X_.col(0);
      break;
    case KalmanCase::kGlobalZ0T:
      e.Z0 = X_.col(0);
      e.T = X_.rightCols(n_);
      break;
  }
  for (int j = 0; j < m_; ++j) {
    const Eigen::MatrixXd Pj = row_covariance(j);
    Eigen::MatrixXd& B = e.P[static_cast<std::size_t>(j)];
    if (case_ == KalmanCase::kGlobalZ0) {
      B(0, 0) = Pj(0, 0);
    } else if (case_ == KalmanCase::kGlobalZ0T) {
      B = Pj;
    } else {
      B.bottomRightCorner(n_, n_) = Pj;
    }
  }
  return e;
}

// ---------------------------------------------------------------------------- LmsIdentifier
LmsIdentifier::LmsIdentifier(const Eigen::MatrixXd& C_initial, const LmsOptions& options)
    : C_(C_initial), options_(options) {
  require(C_.rows() > 0 && C_.cols() > 0 && C_.allFinite(), "LmsIdentifier: bad C_initial");
  if (options_.k.size() == 0) options_.k = Eigen::VectorXd::Constant(C_.rows(), options_.Ks);
  require(options_.k.size() == C_.rows() && options_.k.allFinite(),
          "LmsIdentifier: k must have n (rows of C) finite entries");
}

UpdateStatus LmsIdentifier::update(const Eigen::VectorXd& theta, const Eigen::VectorXd& y) {
  require(theta.size() == C_.rows(), "LmsIdentifier::update: theta has wrong size");
  require(y.size() == C_.cols(), "LmsIdentifier::update: y has wrong size");
  if (!all_finite(theta) || !all_finite(y)) return UpdateStatus::kInvalidInput;
  if (!has_previous_) {
    has_previous_ = true;
    theta_prev_ = theta;
    y_prev_ = y;
    return UpdateStatus::kFirstSample;
  }
  const Eigen::VectorXd dtheta = theta - theta_prev_;
  const Eigen::VectorXd dZ = y - y_prev_;
  theta_prev_ = theta;
  y_prev_ = y;
  const Eigen::VectorXd eps = dtheta - C_ * dZ;  // 6.43
  Eigen::VectorXd k = options_.k;
  if (options_.normalized) k /= (options_.epsilon + dZ.squaredNorm());
  C_ += 2.0 * (k.asDiagonal() * eps) * dZ.transpose();  // 6.47 for all rows
  return dZ.squaredNorm() > 0.0 ? UpdateStatus::kUpdated : UpdateStatus::kNotInformative;
}

Estimate LmsIdentifier::estimate() const {
  Estimate e;
  e.model = Model::kLocal;
  e.C = C_;
  e.T = pseudo_inverse(C_);
  e.Z0 = Eigen::VectorXd::Zero(e.T.rows());
  e.P.assign(static_cast<std::size_t>(e.T.rows()),
             Eigen::MatrixXd::Zero(e.T.cols() + 1, e.T.cols() + 1));
  return e;
}

Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& A, double rcond) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s.size() > 0 ? s(0) : 0.0;
  Eigen::VectorXd sinv = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s(i) > rcond * smax && s(i) > 0.0) sinv(i) = 1.0 / s(i);
  }
  return svd.matrixV() * sinv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace hhc::control
