#pragma once
// Identification of the HHC model parameters, report section 6.3.
//
// Every identifier is fed, once per HHC iteration, the control theta that was applied and the
// measured harmonics y it produced (Eqn 6.4: y = Z + V). It keeps whatever history it needs (the
// local and LMS forms difference consecutive samples) and exposes an Estimate that the controllers
// of controller.hpp consume.

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace hhc::control {

// Section 6.2: global model Z(i+1) = Z0 + T theta(i) (6.1); local model dZ = T dtheta (6.2-6.3).
enum class Model { kLocal, kGlobal };

// What the controllers know about the plant.
struct Estimate {
  Model model = Model::kGlobal;
  Eigen::VectorXd Z0;  // m: baseline vibration (global); zeros and unused for the local model
  Eigen::MatrixXd T;   // m x n: transfer matrix
  // Covariance of the row [Z0_j, T_j] of C = [Z0 T] (Eqns 6.34, 6.39), one (n+1)x(n+1) block per
  // row j: P(0,0) = P11_j, P(0,1:) = P12_j, P(1:,1:) = P22_j. Parameters that are not identified
  // (Z0 in cases 1-2, T in case 3) have zero covariance. Empty means "all zero".
  std::vector<Eigen::MatrixXd> P;
  // LMS inverse C (n x m, Eqn 6.41); empty unless an LMS identifier produced the estimate.
  Eigen::MatrixXd C;

  int m() const { return static_cast<int>(T.rows()); }
  int n() const { return static_cast<int>(T.cols()); }
  double P11(int j) const;
  Eigen::RowVectorXd P12(int j) const;
  Eigen::MatrixXd P22(int j) const;

  // Parameters known exactly (zero covariance).
  static Estimate known(Model model, const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T);
};

// Outcome of one identifier update.
enum class UpdateStatus {
  kUpdated,         // measurement update done
  kFirstSample,     // local/LMS forms: the first sample is only stored (nothing to difference)
  kNotInformative,  // innovation variance h'Ph + R <= 0 (e.g. R = 0 and dtheta = 0): no gain,
                    // covariance projected (P += Q) only; never a division by zero
  kInvalidInput,    // non-finite theta or y: sample ignored, state unchanged
};
const char* to_string(UpdateStatus s);

class Identifier {
 public:
  virtual ~Identifier() = default;
  // theta: control applied (n); y: measured harmonics (m). Throws std::invalid_argument on a
  // dimension mismatch.
  virtual UpdateStatus update(const Eigen::VectorXd& theta, const Eigen::VectorXd& y) = 0;
  virtual Estimate estimate() const = 0;
  virtual std::string name() const = 0;
};

// No identification: a constant estimate (fixed-gain control, or a controller with known plant).
class NoIdentification final : public Identifier {
 public:
  explicit NoIdentification(Estimate e) : estimate_(std::move(e)) {}
  UpdateStatus update(const Eigen::VectorXd&, const Eigen::VectorXd&) override {
    return UpdateStatus::kUpdated;
  }
  Estimate estimate() const override { return estimate_; }
  std::string name() const override { return "none"; }

 private:
  Estimate estimate_;
};

// ---------------------------------------------------------------------------------------------
// Kalman filter identification, Eqns 6.12-6.40, inputs of Table 6.1.
//
// Case numbering follows Table 6.1 and Eqns 6.25-6.32 (the numbered list of section 6.3.1 swaps
// cases 2 and 3; see docs/hhc.md):
//   case 1: local model,  x_j = T_j,          z = dy_j,             H = dtheta
//   case 2: global model, x_j = T_j,          z = y_j - Z0_j,       H = theta    (Z0 known)
//   case 3: global model, x_j = Z0_j,         z = y_j - T_j theta,  H = 1        (T known)
//   case 4: global model, x_j = [Z0_j, T_j],  z = y_j,              H = [1; theta]
enum class KalmanCase { kLocalT = 1, kGlobalT = 2, kGlobalZ0 = 3, kGlobalZ0T = 4 };

enum class CovarianceForm {
  kPerRow,  // each row j has its own P_j (Eqns 6.21-6.23, 6.29-6.31, 6.36-6.38)
  kShared,  // one P and one gain K for all rows (matrix forms 6.24, 6.32, 6.40)
};

// Noise and initial-covariance parameters (section 9.3 notation).
struct KalmanNoise {
  double V = 0.3e-7;     // R: variance of the scalar observation noise of each row
  double W0 = 0.5e-2;    // Q entry for Z0_j (random walk 6.6)
  double WT = 0.5e-2;    // Q entry for each element of T_j (random walk 6.5)
  double P0_Z0 = 0.5e-2; // initial variance of Z0_j
  double P0_T = 0.5e-2;  // initial variance of each element of T_j
  // Optional per-row scale s_j (size m): row j uses s_j * (R, Q, P0). Empty means all ones. With a
  // common ratio Q_j / R_j the shared form is exact (the assumption stated before Eqn 6.24).
  Eigen::VectorXd row_scale;

  // Section 9.3, first study: W0 = WT = P0 = 0.5e-2, V = 0.3e-7.
  static KalmanNoise first_study();
  // Section 9.3, later study (controllers 1 and 4): V = W = W0 = 0.3e-7, P0 = 0.3e-5.
  static KalmanNoise later_study();
  // Every variance (V, W0, WT, P0_Z0, P0_T) times s > 0: the same tuning in other units of Z and
  // T (variances scale with the square of the unit; docs/validation-hhc.md "Kalman noise in our units").
  KalmanNoise scaled(double s) const;
};

class KalmanIdentifier final : public Identifier {
 public:
  // Z0_initial (m) and T_initial (m x n) are the initial estimates, and the known values for the
  // parameters a case does not identify (Z0 in case 2, T in case 3). Case 1 ignores Z0_initial.
  KalmanIdentifier(KalmanCase kalman_case, CovarianceForm form, const KalmanNoise& noise,
                   const Eigen::VectorXd& Z0_initial, const Eigen::MatrixXd& T_initial);

  UpdateStatus update(const Eigen::VectorXd& theta, const Eigen::VectorXd& y) override;
  Estimate estimate() const override;
  std::string name() const override;

  KalmanCase kalman_case() const { return case_; }
  CovarianceForm form() const { return form_; }
  // State dimension per row: n (cases 1, 2), 1 (case 3), n + 1 (case 4).
  int state_size() const { return d_; }
  // Covariance of x_j (d x d), the Kalman P_j of Table 6.1's x.
  Eigen::MatrixXd row_covariance(int j) const;
  // Per-row states as rows of X (m x d): T (cases 1, 2), Z0 (case 3), [Z0 T] (case 4).
  const Eigen::MatrixXd& states() const { return X_; }

 private:
  KalmanCase case_;
  CovarianceForm form_;
  int m_, n_, d_;
  Eigen::VectorXd Z0_known_;
  Eigen::MatrixXd T_known_;
  Eigen::VectorXd scale_;
  double R_;
  Eigen::MatrixXd Q_;               // d x d, unscaled
  Eigen::MatrixXd X_;               // m x d
  std::vector<Eigen::MatrixXd> P_;  // m blocks (per row) or 1 (shared, unscaled)
  bool has_previous_ = false;
  Eigen::VectorXd theta_prev_, y_prev_;
};

// ---------------------------------------------------------------------------------------------
// LMS identification of the inverse C of T (Jacklin), Eqns 6.41-6.49:
//   eps = dtheta - C dZ (6.43);  C <- C + 2 diag(k) (dtheta - C dZ) dZ^T   (6.47 row by row).
// (6.48 as printed does not conform dimensionally; see docs/hhc.md.)
struct LmsOptions {
  double Ks = 0.3;          // gain K_s of 6.44, used for every row when k is empty (report: 0.3)
  Eigen::VectorXd k;        // optional per-row gains k_j (size n) of 6.47/6.49
  // Extension (not in the report): divide the gain by (epsilon + dZ'dZ) -- normalized LMS, which
  // makes the step independent of the scale of Z. Off by default.
  bool normalized = false;
  double epsilon = 1e-12;
};

class LmsIdentifier final : public Identifier {
 public:
  // C_initial: n x m (e.g. the pseudo-inverse of a baseline T, see pseudo_inverse()).
  LmsIdentifier(const Eigen::MatrixXd& C_initial, const LmsOptions& options);
  UpdateStatus update(const Eigen::VectorXd& theta, const Eigen::VectorXd& y) override;
  // model = kLocal, C = identified inverse, T = pseudo-inverse of C (for records only).
  Estimate estimate() const override;
  std::string name() const override { return "lms"; }
  const Eigen::MatrixXd& C() const { return C_; }

 private:
  Eigen::MatrixXd C_;
  LmsOptions options_;
  bool has_previous_ = false;
  Eigen::VectorXd theta_prev_, y_prev_;
};

// Moore-Penrose pseudo-inverse by SVD, singular values below rcond * s_max treated as zero.
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& A, double rcond = 1e-12);

}  // namespace hhc::control
